"""Data files shipped inside the package, each opening with ``#`` lines that name its source, how it
was obtained and its units; read through ``importlib.resources``, so they are found wherever the
package is installed."""

from importlib.resources import files
from importlib.resources.abc import Traversable


def data_file(name: str) -> Traversable:
    """The packaged data file ``name`` (e.g. ``"gondret2002_St152_exp_gap.csv"``)."""
    path = files(__name__) / name
    if not path.is_file():
        raise FileNotFoundError(f"orelift data file {name!r} is not installed with the package")
    return path


def csv_rows(name: str) -> list[str]:
    """The lines of a packaged CSV file without its ``#`` header, the column names first."""
    return [line for line in data_file(name).read_text().splitlines() if not line.startswith("#")]
