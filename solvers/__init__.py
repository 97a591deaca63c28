"""Pure numerics: arrays and small dataclasses in, arrays out (docs/EXTENDING.md, "The house").

numba keeps the compiled kernels on disk (``cache=True``) and, to know whether an entry is
still good, looks only at the file that defines the kernel: a kernel that inlines or calls a
helper from another file (every kernel calls ``step/``) would load stale machine code after
that helper changed. So the package puts numba's cache in a folder named by a digest of all its
source files, under ``$NUMBA_CACHE_DIR`` (default ``solvers/__pycache__/numba``): a change
anywhere in ``solvers/`` compiles the kernels afresh, once; an unchanged tree loads them.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba


def source_digest(root: Path | None = None) -> str:
    """sha256 of every source file of the package under ``root`` (this package's folder), names
    and bytes: what a compiled kernel or a kept prepared run (``modal/cache.py``) was made by."""
    root = root or Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted(root.rglob("*.py")):
        h.update(f.relative_to(root).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()


SOURCE_DIGEST = source_digest()


def _kernel_cache_dir(root: Path | None = None) -> str:
    """numba's cache folder for the package's sources under ``root`` (this package's folder)."""
    digest = SOURCE_DIGEST if root is None else source_digest(root)
    base = os.environ.get("NUMBA_CACHE_DIR") or str(Path(__file__).resolve().parent / "__pycache__" / "numba")
    return os.path.join(base, "solvers-" + digest[:16])


# read when each @njit(cache=True) kernel is defined (numba falls back to its own locations where
# this folder cannot be written)
numba.config.CACHE_DIR = _kernel_cache_dir()
