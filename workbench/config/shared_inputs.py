"""A large file input (a measured profile, a base-motion history) parsed once and shared.

``read_columns(path, digest, names)`` reads a CSV input pinned by content; ``columns(...)`` is ``read_columns`` for files of ``SHARED_MIN_BYTES``
or more: the first process that needs a file's columns parses it (``read_columns``: the CSV
checked, and its content pinned by ``digest``, the sha256 of its bytes) and writes them as a
float64 ``.npy`` named by that digest under ``input_cache_dir()``; every other process (the
pool's workers, later studies) maps that file read-only instead of reading and parsing the CSV
again.  The entry is content-addressed: it holds the columns of exactly the bytes ``digest``
names, so using it is as pinned as reading the file (an edited CSV has another digest).  A
cache that cannot be written is skipped (the process parses the file itself).

Measured (``python -m bench.large_input``) on an 80 MB profile of 2.4 million rows, building a
case from it and validating it again as a worker does, on the 2-core development machine:
before, every process parsed it, 858 MB peak RSS and ~25 s each; now the first process does
(858 MB, ~25 s, once) and every other one maps the entry: 348 MB peak and ~2 s (what remains
is hashing the file and the tuples of floats the solvers' parameters hold).
"""
from __future__ import annotations

import csv
import hashlib
import io
import os
import tempfile
from functools import lru_cache

class InputChanged(Exception):
    """A file input's bytes differ from the sha256 its case (and so its run key) holds: the
    file was edited after the study read it.  Not a ValueError, so pydantic passes it on
    unwrapped: in a worker the run fails with this one line (stored as failed, computed again
    by the next study, which reads and hashes the file anew); on the command line it is exit 2."""


@lru_cache(maxsize=64)
def read_columns(path: str, digest: str, names: tuple[str, str]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The two named columns of a CSV file with a header row, as floats, the first strictly
    increasing; ValueError with the file name otherwise.

    Pinned by content: the bytes read are hashed and must be the ones ``digest`` (the sha256
    taken when the study read the file, part of the case and so of its run key) names, else
    ``InputChanged``.  So a result is only ever computed from, and stored under the key of,
    the bytes it was keyed on, whichever process reads the file and whenever: a file edited
    mid-study fails the runs that read it after the edit instead of storing them under the old
    content's key.  (The alternative, shipping the content inside the case, would put the
    whole file into every run record and into every worker task.)  The cache is keyed on the
    digest and holds only verified content; a failed read is not cached."""
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
        text = raw.decode("utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ValueError(f"cannot read '{path}' ({getattr(exc, 'strerror', None) or exc})") from None
    now = hashlib.sha256(raw).hexdigest()
    if now != digest:
        raise InputChanged(f"'{path}' changed after the study read it (sha256 {now[:12]}..., keyed on "
                           f"{str(digest)[:12]}...): not computed from it; restore the file, or rerun the "
                           "study to use its new content")
    rows = list(csv.reader(io.StringIO(text, newline="")))
    head = [h.strip() for h in rows[0]] if rows else []
    missing = [n for n in names if n not in head]
    if missing:
        raise ValueError(f"'{path}' has columns {', '.join(head) or '(none)'}; needs a header row with "
                         f"columns {' and '.join(names)}")
    ia, ib = head.index(names[0]), head.index(names[1])
    a, b = [], []
    for ln, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        try:
            a.append(float(row[ia]))
            b.append(float(row[ib]))
        except (ValueError, IndexError):
            raise ValueError(f"'{path}' line {ln}: not a number in column {names[0]} or {names[1]}") from None
    if len(a) < 2:
        raise ValueError(f"'{path}': needs at least two rows of {names[0]}, {names[1]}")
    if any(y <= x for x, y in zip(a, a[1:])):
        raise ValueError(f"'{path}': column {names[0]} must be strictly increasing")
    if not all(map(lambda v: v == v and abs(v) != float("inf"), a + b)):
        raise ValueError(f"'{path}': values must be finite numbers")
    return tuple(a), tuple(b)



SHARED_MIN_BYTES = 1 << 20   # below 1 MB a parse costs well under a second and ~15 MB


def input_cache_dir() -> str | None:
    """$WORKBENCH_INPUT_CACHE, default .cache/inputs under the working directory (beside the
    mode cache); an empty value turns it off."""
    d = os.environ.get("WORKBENCH_INPUT_CACHE", os.path.join(".cache", "inputs"))
    return d or None


@lru_cache(maxsize=16)
def columns(path: str, digest: str, names: tuple[str, str]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The two named columns of the CSV ``path`` whose content has sha256 ``digest`` (as
    ``read_columns``, whose errors it raises), through the shared cache for a large file."""
    import numpy as np

    folder = input_cache_dir()
    try:
        large = os.path.getsize(path) >= SHARED_MIN_BYTES
    except OSError:
        large = False                      # read_columns says why it cannot be read
    if folder is None or not large or not digest:
        return read_columns(path, digest, names)
    entry = os.path.join(folder, f"{digest}-{names[0]}-{names[1]}.npy")
    try:
        arr = np.load(entry, mmap_mode="r")
        if arr.ndim == 2 and arr.shape[0] == 2 and arr.shape[1] >= 2:
            return tuple(arr[0].tolist()), tuple(arr[1].tolist())
    except (OSError, ValueError):
        pass                               # not there yet (or a damaged entry): parse and write it
    a, b = read_columns(path, digest, names)
    try:
        os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, prefix=".input-", suffix=".npy")
        try:
            with os.fdopen(fd, "wb") as fh:
                np.save(fh, np.array([a, b], dtype=float))
            os.replace(tmp, entry)         # atomic: a reader sees the whole entry or none
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    except OSError:
        pass
    read_columns.cache_clear()             # this process keeps one copy: the one returned
    return a, b
