"""A prepared modal run on disk: what ``modal.run_variants`` reads of a catenary at one mesh,
mode selection and time step (the basis reduced to the contact wire, droppers, dampers and
supports, its residual flexibility and the Newmark step blocks), one ``.npy`` file per array,
memory-mapped on load.

A hit skips the FE assembly, the statics, the modal basis's matrix-hashed key and the step
blocks: the run reads the pages of the rows it touches (the contact-wire rows the contact
point passes, the dropper and support rows), so loading costs milliseconds whatever the size
of the basis. The key is the parameters themselves (catenary, modal options, element length,
time step, Newmark constants) with the numerics version and the source of ``solvers/``: any
change to the code that builds an entry makes new keys, never a stale hit.

Writes go to a temporary folder renamed into place (atomic): concurrent runs never read a
partial entry; two processes that miss together both build it and the second rename is
dropped.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from .. import SOURCE_DIGEST
from ..version import NUMERICS_VERSION

FORMAT = 1   # bump when the content of an entry changes


def key(*params) -> str:
    """Key of the entry for ``params`` (frozen parameter dataclasses and numbers: their repr
    is exact)."""
    text = f"modal-prepared-{FORMAT}|{NUMERICS_VERSION}|{SOURCE_DIGEST}|{params!r}"
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _folder(cache_dir: str | os.PathLike, k: str) -> Path:
    return Path(cache_dir) / "prepared" / k


def exists(cache_dir: str | os.PathLike, k: str) -> bool:
    """Whether entry ``k`` is stored (complete: its ``meta.json`` is written last)."""
    return (_folder(cache_dir, k) / "meta.json").is_file()


def load(cache_dir: str | os.PathLike, k: str) -> tuple[dict[str, np.ndarray], dict] | None:
    """(arrays memory-mapped copy-on-write, scalars) of entry ``k``, or None (missing or
    unreadable: rebuilt and overwritten)."""
    folder = _folder(cache_dir, k)
    try:
        meta = json.loads((folder / "meta.json").read_text())
        arrays = {name: np.load(folder / f"{name}.npy", mmap_mode="c", allow_pickle=False)
                  for name in meta["arrays"]}
    except (OSError, KeyError, ValueError):
        return None
    return arrays, meta["scalars"]


def save(cache_dir: str | os.PathLike, k: str, arrays: dict[str, np.ndarray], scalars: dict,
         replace: bool = False) -> None:
    """Store entry ``k`` (after a miss); an unreadable entry of that key is replaced, and
    any where ``replace`` (one the caller could not use)."""
    folder = _folder(cache_dir, k)
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=folder.parent, suffix=".tmp"))
    try:
        for name, a in arrays.items():
            np.save(tmp / f"{name}.npy", np.ascontiguousarray(a), allow_pickle=False)
        (tmp / "meta.json").write_text(json.dumps({"arrays": sorted(arrays), "scalars": scalars}))
        if folder.exists() and (replace or load(cache_dir, k) is None):
            shutil.rmtree(folder, ignore_errors=True)
        try:
            os.rename(tmp, folder)
        except OSError:
            if not folder.exists():
                raise          # else another process stored its (identical) entry first
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
