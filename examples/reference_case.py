"""The paper's reference case (f·D/U = 0.1, A/D = 1.0): run it, print the metrics (30)-(34), and
save the time histories of the last periods.

    python examples/reference_case.py            # writes reference_case.png here
"""

from pathlib import Path

from orelift import load_case, simulate
from orelift.plotting import time_histories


def main(out: Path = Path("."), periods: int = 40, averaging_periods: int = 20) -> dict:
    case = load_case(None, {"run.periods": periods, "run.averaging_periods": averaging_periods})
    result = simulate(case)
    print(f"status {result.status}: {result.explanation}")
    for name, value in result.metrics.items():
        print(f"  {name:24s} {value}")
    fig, _ = time_histories(result)
    fig.savefig(out / "reference_case.png", dpi=100)
    return result.metrics


if __name__ == "__main__":
    main()
