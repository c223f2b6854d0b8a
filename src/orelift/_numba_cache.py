"""Keep numba's on-disk cache consistent with the package source.

numba (``cache=True``) re-validates a cached function only against its own file, not the files
of the functions it calls, so an edit or an upgrade of a callee in another module can leave a
stale compiled caller. The cache is dropped whenever the package source changes.
"""

import hashlib
from pathlib import Path

PACKAGE = Path(__file__).parent


def source_digest() -> str:
    h = hashlib.sha1()
    for f in sorted(PACKAGE.rglob("*.py")):
        h.update(f.relative_to(PACKAGE).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def ensure_fresh() -> None:
    """Delete the package's numba cache files if the source changed since they were written."""
    stamp = PACKAGE / "__pycache__" / "orelift-source.sha1"
    digest = source_digest()
    try:
        if stamp.exists() and stamp.read_text() == digest:
            return
        for f in PACKAGE.rglob("*.nb[ic]"):
            f.unlink()
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:  # a read-only installation: numba cannot cache there either
        pass
