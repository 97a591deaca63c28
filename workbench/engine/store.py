"""The run store: a small protocol (``RunStore``) and its file implementation (``FileStore``).

``RunStore`` is what the executor (``workbench.engine.execute``) and the studies need of a store,
after Optuna's storages: ``get`` / ``get_valid`` a record by key, ``put`` / ``put_failed`` one,
``claim`` / ``release`` a key while computing it, ``keys`` (list) the stored runs, ``verify`` the
whole store. A networked store (a database, an object store) is one class with these methods.

Content-addressed file store.

A run's key is the SHA-256 of its full canonical case JSON (every model, solver and
analysis field, sorted keys) plus the version of the code that computes it, so a changed
input or solver never reuses an old result.  Each run is one JSON file
``runs/<k[:2]>/<key>.json`` (statistics) and optionally ``histories/<k[:2]>/<key>.npz``,
each written to a temporary file and moved into place with ``os.replace``: a killed
process leaves either the whole result or nothing, never half a file.  (No fsync: after an
operating-system crash a record may be empty, and an unreadable record counts as missing,
so the run is simply computed again.)

Self-checking records.  Every record carries its ``key`` and a ``checksum`` (sha256 of the
canonical JSON of the record without it), and ``histories_sha256`` when it has histories (the
sha256 of the ``.npz`` bytes).  A record is *damaged* when it cannot be read (``unreadable``:
permissions, not JSON, not UTF-8), is not of the record's shape (``shape``: not an object, a
field missing or of the wrong type, a statistic that is not a finite number), its checksum
does not match (``checksum``: an edited byte), or its key is not its file name or not the key
of the case and version it holds (``key``: another run's record in its place); its histories
are damaged when their file does not match ``histories_sha256`` or cannot be loaded
(``histories``).  A damaged record counts as missing: it is moved aside to
``quarantine/<kind>/`` (kept for diagnosis; left in place if the store is read-only, and then
replaced when the run is stored), counted in ``FileStore.damaged`` (a study reports "N damaged
records recomputed") and the run is computed again.  Records written before checksums existed
have none: their shape and key are checked, not their content, so an existing store is served
as it is, not recomputed.  ``verify`` checks a whole store (``store verify``).

Records carry ``"status"``: ``"ok"`` or ``"failed"`` (with ``"error"``, a one-line reason);
records written before statuses existed count as ok.  ``get`` returns any record,
``get_valid`` only an ok one: a failed record is kept for diagnosis, never served as a
result, and the next study that needs the run computes it again and overwrites it.

Claims: a process that is about to compute a run creates ``claims/<k[:2]>/<key>`` with
``O_CREAT | O_EXCL`` (atomic: exactly one process gets it), holding its pid, host and start
time, and refreshes its mtime while it holds it (heartbeat).  Another process that finds a
live claim waits for the record instead of computing the run.  A claim is stale, and taken
over, when its pid is dead (same host) or it was not refreshed for ``claim_timeout_s``.
Claims are removed when the run is stored (ok or failed) or given up.  A process-pool worker
notes in ``running/<first key of its chunk>`` which run of its chunk it is at, so an executor
whose worker process died can tell the run it was computing from those not yet started; the
mark names the process that dispatched the chunk (its host and pid), so ``sweep``, called when a
study ends, removes the marks of dead studies along with their stale claims.
"""
from __future__ import annotations

import hashlib
import io
import json
import math
import os
import re
import shutil
import socket
import tempfile
import threading
import time
import uuid
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ..config.renames import RENAMED

DEFAULT_ROOT = "results/store"
HOST = socket.gethostname()
_TOKEN = uuid.uuid4().hex          # this process's claims (a forked child has another pid)
_HELD: set[tuple[str, str]] = set()   # (store root, key) claimed by this process
_HELD_LOCK = threading.Lock()
_MARK_OWNER: dict[int, int] = {}   # pid -> its parent when it first marked (a pool worker: its study)
DAMAGE_KINDS = ("unreadable", "shape", "key", "checksum", "histories")


def canonical_json(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=True)


# Fields renamed after run keys were first computed (config/renames.py), by section, today's name ->
# the first: the key hashes a case under the first names, so a rename moves no stored run's key.
KEY_NAMES = {section: {new: old for old, new in names.items()} for section, names in RENAMED.items()}


def key_form(case: dict) -> dict:
    """The case as its run key hashes it: renamed fields under their first names (``KEY_NAMES``)."""
    out = case
    for section, names in KEY_NAMES.items():
        sub = case.get(section) if isinstance(case, dict) else None
        if isinstance(sub, dict) and any(n in sub for n in names):
            out = {**out, section: {names.get(k, k): v for k, v in sub.items()}}
    return out


def run_key(case: dict, version: str) -> str:
    return hashlib.sha256((canonical_json(key_form(case)) + "\n" + version).encode()).hexdigest()


def default_root() -> Path:
    return Path(os.environ.get("WORKBENCH_STORE", DEFAULT_ROOT))


def atomic_write(path: Path, write) -> None:
    """Write ``path`` through a temporary file moved into place: a reader sees all of it or nothing."""
    for attempt in range(5):   # ``store clear`` may remove the folder between mkdir and mkstemp
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=path.suffix)
            break
        except FileNotFoundError:
            if attempt == 4:
                raise
        except OSError as exc:     # read-only, full: name the file, not the temporary one
            raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.chmod(tmp, 0o644)
        try:
            os.replace(tmp, path)
        except FileNotFoundError:   # the folder was cleared meanwhile: write again
            atomic_write(path, write)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError) and (not exc.filename or ".tmp-" in str(exc.filename)):
            # a full disk fails the write(), which names no file: name the one being written
            raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
        raise


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def record_checksum(rec: dict) -> str:
    """sha256 of the record's canonical JSON without its ``checksum``."""
    return hashlib.sha256(canonical_json({k: v for k, v in rec.items() if k != "checksum"}).encode()).hexdigest()


# A record file is the canonical JSON of the record without its checksum, with the checksum (of
# exactly those bytes) appended as its last member: checked on the raw bytes, no re-serialising.
_CHECKSUM_TAIL = re.compile(rb',"checksum":"([0-9a-f]{64})"}\s*\Z')


def _record_bytes(record: dict) -> bytes:
    body = canonical_json({k: v for k, v in record.items() if k != "checksum"}).encode()
    return body[:-1] + b',"checksum":"' + hashlib.sha256(body).hexdigest().encode() + b'"}'


def _checksum_ok(rec: dict, raw: bytes | None) -> bool:
    m = _CHECKSUM_TAIL.search(raw) if raw is not None else None
    if m is None:   # not as written by ``_record`` (re-serialised by hand?): judge the content itself
        return rec["checksum"] == record_checksum(rec)
    return m.group(1).decode() == rec["checksum"] and \
        hashlib.sha256(raw[:m.start()] + b"}").hexdigest() == rec["checksum"]


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def check_record(key: str, rec: Any, raw: bytes | None = None) -> str | None:
    """Why the record read (as ``raw`` bytes) from ``runs/../<key>.json`` is damaged (a
    ``DAMAGE_KINDS`` name), or None.  A record with a valid checksum was checked against its
    case's key when it was written (``FileStore._record``); one without (written before checksums
    existed) is checked for shape, and its key against its case and version."""
    if not isinstance(rec, dict) or not all(isinstance(rec.get(f), t) for f, t in
                                            (("key", str), ("version", str), ("case", dict), ("result", dict))):
        return "shape"
    status, pans = rec.get("status", "ok"), rec["result"].get("pantographs")
    if status not in ("ok", "failed") or (status == "failed" and not isinstance(rec.get("error"), str)):
        return "shape"
    if not isinstance(pans, list) or not all(isinstance(s, dict) for s in pans):
        return "shape"
    if status == "ok" and not all(_finite(v) for s in pans for v in s.values()):
        return "shape"
    if not isinstance(rec.get("histories_sha256", ""), str) or not isinstance(rec.get("checksum", ""), str):
        return "shape"
    if "checksum" in rec:
        if not _checksum_ok(rec, raw):
            return "checksum"
        return None if rec["key"] == key else "key"
    if rec["key"] != key or run_key(rec["case"], rec["version"]) != key:
        return "key"
    return None


def _judge(path: Path, key: str) -> tuple[dict | None, str | None, bytes | None]:
    """(record, None, raw) if intact, (None, kind, raw) if damaged, (None, None, None) if missing."""
    raw = None
    try:
        raw = path.read_bytes()
        rec = json.loads(raw)
        kind = check_record(key, rec, raw)
    except FileNotFoundError:
        return None, None, None
    except (OSError, ValueError):    # ValueError: not JSON, not UTF-8
        return None, "unreadable", raw
    return (rec, None, raw) if kind is None else (None, kind, raw)


def record_ok(rec: dict | None) -> bool:
    """A record is a valid result unless it says it failed (old records have no status)."""
    return rec is not None and rec.get("status", "ok") == "ok"


@runtime_checkable
class RunStore(Protocol):
    """What the engine needs of a run store (``FileStore`` is the one implementation)."""

    root: Any
    claim_timeout_s: float
    heartbeat_s: float

    def get(self, key: str) -> dict | None:
        """The record {key, version, case, result, status[, error], ...} or None."""

    def get_valid(self, key: str) -> dict | None:
        """The record if it holds a valid (ok) result, else None."""

    def put(self, key: str, case: dict, version: str, result: dict) -> None:
        """Store a run's result (``result["histories"]``, if any, kept beside it)."""

    def put_failed(self, key: str, case: dict, version: str, error: str) -> None:
        """Keep a failed run for diagnosis; never served as a result."""

    def has_histories(self, key: str, rec: dict | None = None) -> bool: ...

    def histories(self, key: str) -> dict: ...

    def claim(self, key: str) -> bool:
        """Claim ``key`` for this process: True if it is ours now, False if a live process holds it."""

    def release(self, key: str) -> None:
        """Give up this process's claim on ``key``."""

    def keys(self) -> list[str]:
        """The keys of the stored runs (list)."""

    def verify(self, quarantine: bool = False) -> dict:
        """Check every record: {records, intact, failed, histories, damaged, files, ...}."""

    # the claims' housekeeping the executor does: a claim's state, a stale claim dropped, the
    # heartbeat; a pool worker's mark of the run of its chunk it is at; what a study found
    def claim_state(self, key: str) -> dict | None: ...

    def drop_stale_claim(self, key: str, state: dict) -> None: ...

    def refresh_claims(self, keys) -> None: ...

    def mark(self, chunk_id: str, text: str) -> None: ...

    def read_mark(self, chunk_id: str) -> str | None: ...

    def drop_mark(self, chunk_id: str) -> None: ...

    def damage_summary(self) -> dict: ...

    def sweep(self) -> dict: ...


class FileStore:
    claim_timeout_s = 600.0   # a claim not refreshed for this long is stale (any host)
    heartbeat_s = 30.0        # how often a process refreshes the claims it holds

    def __init__(self, root: str | Path | None = None, *, repair: bool = True):
        self.root = Path(root) if root is not None else default_root()
        self.repair = repair                  # move damaged records aside (False: a dry run only reads)
        self.damaged: dict[str, str] = {}     # file name -> damage kind, as this object found them

    def _path(self, kind: str, key: str, suffix: str) -> Path:
        return self.root / kind / key[:2] / f"{key}{suffix}"

    # ------------------------------------------------------------------ runs
    def get(self, key: str) -> dict | None:
        """The stored record {key, version, case, result, created, status[, error], checksum
        [, histories_sha256]} or None (a failed record too: see ``get_valid``); a damaged
        record is None, moved aside and counted (``check_record``)."""
        rec, kind = self._read(key)
        return rec if kind is None else None

    def _read(self, key: str) -> tuple[dict | None, str | None]:
        """(record, None), (None, None) when missing, or (None, damage kind) after setting it aside."""
        path = self._path("runs", key, ".json")
        rec, kind, raw = _judge(path, key)
        if kind is not None:
            self._set_aside(path, kind, raw)
        return rec, kind

    def _set_aside(self, path: Path, kind: str, raw: bytes | None) -> None:
        """Count a damaged file and move it to ``quarantine/<kind>/`` (if it is still the one judged)."""
        self.damaged[path.name] = kind
        if not self.repair:
            return
        try:
            if raw is not None and path.read_bytes() != raw:
                return                    # rewritten meanwhile (another study stored the run)
            dest = self.root / "quarantine" / kind / f"{path.stem}.{uuid.uuid4().hex[:8]}{path.suffix}"
            dest.parent.mkdir(parents=True, exist_ok=True)
            os.replace(path, dest)
        except OSError:
            pass   # gone already, or a read-only store: it counts as missing all the same

    def damage_summary(self) -> dict:
        """{count, by_kind, quarantine} of the damaged records this object found."""
        by_kind: dict[str, int] = {}
        for kind in self.damaged.values():
            by_kind[kind] = by_kind.get(kind, 0) + 1
        return {"count": len(self.damaged), "by_kind": by_kind, "quarantine": str(self.root / "quarantine")}

    def get_valid(self, key: str) -> dict | None:
        """The record if it holds a valid result; None when missing, unreadable or failed."""
        rec = self.get(key)
        return rec if record_ok(rec) else None

    def _record(self, key: str, record: dict) -> None:
        record["created"] = datetime.now(timezone.utc).isoformat(timespec="seconds")
        data = _record_bytes(record)
        rec = json.loads(data)   # what a reader will judge: never store a damaged one
        why = check_record(key, rec, data) or (
            None if record.get("status") == "failed" or run_key(rec["case"], rec["version"]) == key else "key")
        if why is not None:
            raise ValueError(f"the record would not read back as valid ({why})")
        atomic_write(self._path("runs", key, ".json"), lambda fh: fh.write(data))

    def put(self, key: str, case: dict, version: str, result: dict) -> None:
        record = {"key": key, "version": version, "case": case, "status": "ok",
                  "result": {k: v for k, v in result.items() if k != "histories"}}
        histories = result.get("histories")
        if histories is not None:
            buf = io.BytesIO()
            np.savez_compressed(buf, **{k: np.asarray(v) for k, v in histories.items()})
            data = buf.getvalue()
            record["histories_sha256"] = hashlib.sha256(data).hexdigest()
            atomic_write(self._path("histories", key, ".npz"), lambda fh: fh.write(data))
        self._record(key, record)

    def put_failed(self, key: str, case: dict, version: str, error: str) -> None:
        """Keep a failed run for diagnosis (``store info`` counts them); never served."""
        self._record(key, {"key": key, "version": version, "case": case, "result": {"pantographs": []},
                           "status": "failed", "error": error})

    def has_histories(self, key: str, rec: dict | None = None) -> bool:
        """Whether the run's histories are stored and intact: their bytes match the record's
        ``histories_sha256`` (older records: the file loads); damaged ones are set aside."""
        path = self._path("histories", key, ".npz")
        if not path.exists():
            return False
        rec = rec if rec is not None else self.get(key)
        expected = (rec or {}).get("histories_sha256")
        raw = None
        try:
            raw = path.read_bytes()
            if expected:
                ok = hashlib.sha256(raw).hexdigest() == expected
            else:
                with np.load(io.BytesIO(raw)) as data:
                    ok = all(data[k] is not None for k in data.files)   # reads (and CRC-checks) each array
        except FileNotFoundError:
            return False
        except Exception:   # noqa: BLE001 -- whatever a garbage file makes numpy or zipfile raise
            ok = False
        if not ok:
            self._set_aside(path, "histories", raw)
        return ok

    def histories(self, key: str) -> dict[str, np.ndarray]:
        with np.load(self._path("histories", key, ".npz")) as data:
            return {k: data[k] for k in data.files}

    # ------------------------------------------------------------------ claims
    def _claim_path(self, key: str) -> Path:
        return self.root / "claims" / key[:2] / key

    def claim(self, key: str) -> bool:
        """Claim ``key`` for this process: True if it is ours now (created, or a stale claim
        taken over), False if a live process holds it."""
        path = self._claim_path(key)
        body = json.dumps({"pid": os.getpid(), "host": HOST, "token": _TOKEN,
                           "started": datetime.now(timezone.utc).isoformat(timespec="seconds")}).encode()
        for _ in range(3):
            path.parent.mkdir(parents=True, exist_ok=True)
            try:
                fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                state = self.claim_state(key)
                if state is None:
                    continue               # released meanwhile: try again
                if state["live"]:
                    return False
                # stale: remove it if it is still the one we judged, then race for it again
                # (two processes taking over at once at worst both compute the run: same result)
                self.drop_stale_claim(key, state)
                continue
            except FileNotFoundError:      # the claims folder was cleared meanwhile
                continue
            try:
                with os.fdopen(fd, "wb") as fh:
                    fh.write(body)
            except OSError as exc:         # a full disk: no empty claim left behind
                try:
                    path.unlink()
                except OSError:
                    pass
                raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
            with _HELD_LOCK:
                _HELD.add((str(self.root), key))
            return True
        return False

    def drop_stale_claim(self, key: str, state: dict) -> None:
        """Remove the claim on ``key`` if it is still the stale one ``state`` describes (a process
        that died between storing its run and releasing the claim leaves one behind).  A claims
        folder that does not let it be removed is an OSError (an environment fault: exit 4),
        not a claim waited on forever."""
        path = self._claim_path(key)
        try:
            current = path.read_bytes()
        except FileNotFoundError:
            return
        except OSError:
            current = b""                  # unreadable: ``claim_state`` judged it as such
        if current == state["raw"]:
            try:
                path.unlink()
            except FileNotFoundError:
                pass

    def claim_state(self, key: str) -> dict | None:
        """None if unclaimed, else the claim's {pid, host, started, age_s, live, raw}."""
        path = self._claim_path(key)
        try:
            raw = path.read_bytes()
            age = time.time() - path.stat().st_mtime
        except FileNotFoundError:
            return None
        except OSError:   # unreadable: treated like a claim being written (live while fresh)
            raw, age = b"", time.time() - path.lstat().st_mtime if path.exists() else 0.0
        try:
            info = json.loads(raw)
            if not isinstance(info, dict):
                raise ValueError(info)
            pid = int(info.get("pid", -1))
        except (ValueError, TypeError):
            # being written right now (created, not yet filled) if fresh; else a wreck
            return {"pid": None, "host": None, "started": None, "age_s": age, "live": age < 5.0, "raw": raw}
        info.pop("token", None)
        info.update(age_s=age, raw=raw, live=self._claim_live(key, raw, age, pid))
        return info

    def _claim_live(self, key: str, raw: bytes, age: float, pid: int) -> bool:
        info = json.loads(raw)
        if age > self.claim_timeout_s:
            return False
        if info.get("host") == HOST:
            if pid == os.getpid():
                with _HELD_LOCK:
                    return info.get("token") == _TOKEN and (str(self.root), key) in _HELD
            return _pid_alive(pid)
        return True

    def release(self, key: str) -> None:
        """Give up this process's claim on ``key`` (the run is stored, failed or abandoned)."""
        with _HELD_LOCK:
            held = (str(self.root), key) in _HELD
            _HELD.discard((str(self.root), key))
        if not held:
            return
        path = self._claim_path(key)
        try:
            info = json.loads(path.read_bytes())
            if info.get("token") == _TOKEN and info.get("pid") == os.getpid():
                path.unlink()
        except (OSError, ValueError, AttributeError):   # gone, unreadable or read-only: left to ``sweep``
            pass

    def refresh_claims(self, keys) -> None:
        """Heartbeat: a claim's mtime says its holder is still at it."""
        for key in keys:
            try:
                os.utime(self._claim_path(key))
            except OSError:
                pass

    # chunk progress marks: which run of a chunk a (possibly dead) worker process was at
    def _mark_path(self, chunk_id: str) -> Path:
        return self.root / "running" / chunk_id

    def mark(self, chunk_id: str, text: str) -> None:
        """Worker side: overwrite the chunk's mark (an existing file is rewritten in place, no
        directory change: cheap next to the records); never fails the run.  A second line names
        the study process that dispatched the chunk (the pool worker's parent, as it was when
        the worker first marked), so ``sweep`` can tell a dead study's marks."""
        owner = _MARK_OWNER.setdefault(os.getpid(), os.getppid())   # keyed by pid: a forked child has its own
        path = self._mark_path(chunk_id)
        body = f"{text}\n{HOST} {owner}".encode()
        for _ in range(2):
            try:
                fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
                try:
                    os.write(fd, body)
                finally:
                    os.close(fd)
                return
            except FileNotFoundError:
                path.parent.mkdir(parents=True, exist_ok=True)
            except OSError:
                return

    def read_mark(self, chunk_id: str) -> str | None:
        """The mark's text (first line), None if there is none."""
        try:
            return self._mark_path(chunk_id).read_text().split("\n", 1)[0]
        except FileNotFoundError:
            return None
        except (OSError, ValueError):
            return ""

    def drop_mark(self, chunk_id: str) -> None:
        try:
            self._mark_path(chunk_id).unlink(missing_ok=True)
        except OSError:
            pass

    def _mark_stale(self, path: Path) -> bool:
        """A mark of a dead study process on this host, or one not rewritten for
        ``claim_timeout_s`` (another host's, or written before marks named their study)."""
        try:
            owner = path.read_text().split("\n")[1].split()
            if owner[0] == HOST:
                return not _pid_alive(int(owner[1]))
        except (OSError, ValueError, IndexError):
            pass
        try:
            return time.time() - path.stat().st_mtime > self.claim_timeout_s
        except OSError:
            return False

    def sweep(self) -> dict:
        """Remove the stale claims (dead or silent holders) and the marks of dead studies: what a
        killed study leaves behind, cleaned when a study ends.  Returns {claims, marks} removed."""
        claims = marks = 0
        for c in self.claims():
            if not c["live"]:
                state = self.claim_state(c["key"])
                if state is not None and not state["live"]:
                    try:
                        self.drop_stale_claim(c["key"], state)
                    except OSError:
                        continue           # read-only claims/: the next study tries again
                    claims += self.claim_state(c["key"]) is None
        for p in (self.root / "running").glob("*"):
            if self._mark_stale(p):
                try:
                    p.unlink()
                    marks += 1
                except OSError:
                    pass
        return {"claims": claims, "marks": marks}

    def claims(self) -> list[dict]:
        out = []
        for p in (self.root / "claims").glob("*/*"):
            if p.name.startswith(".tmp-"):
                continue
            st = self.claim_state(p.name)
            if st is not None:
                st.pop("raw", None)
                out.append({"key": p.name, **st})
        return out

    # ------------------------------------------------------------------ maintenance
    def _records(self) -> list[Path]:
        return [p for p in (self.root / "runs").glob("*/*.json") if not p.name.startswith(".tmp-")]

    def keys(self) -> list[str]:
        """The keys of the stored run records (intact or not: ``get`` judges each)."""
        return sorted(p.stem for p in self._records())

    def info(self) -> dict:
        """Counts of the store's records (damaged ones by kind, never an error), histories,
        bytes, versions and claims; reads only."""
        runs = self._records()
        hist = [p for p in (self.root / "histories").glob("*/*.npz") if not p.name.startswith(".tmp-")]
        versions: dict[str, int] = {}
        damaged: dict[str, int] = {}
        failed = 0
        for p in runs:
            rec, kind, _ = _judge(p, p.stem if p.parent.name == p.stem[:2] else "")
            if kind is not None:
                damaged[kind] = damaged.get(kind, 0) + 1
                v = "damaged"
            elif rec is None:
                continue                      # removed meanwhile
            else:
                v = rec["version"]
                failed += not record_ok(rec)
            versions[v] = versions.get(v, 0) + 1
        size = 0
        for p in runs + hist:
            try:
                size += p.stat().st_size
            except OSError:
                pass
        claims = self.claims()
        live = [c for c in claims if c["live"]]
        return {"root": str(self.root), "runs": len(runs), "failed": failed, "histories": len(hist),
                "bytes": size, "versions": versions, "damaged": damaged, "claims": len(claims),
                "claims_live": len(live), "claims_stale": len(claims) - len(live),
                "claim_holders": sorted({f"{c['host']}:{c['pid']}" for c in live})}

    def verify(self, quarantine: bool = False) -> dict:
        """Check every record (and the histories of every intact one) as a study would:
        {root, records, intact, failed, histories, damaged: {kind: n}, files: [damaged paths],
        quarantined}; a record whose histories are damaged is intact (its statistics are served);
        ``quarantine``: also move the damaged ones aside (a study would do it when it needs them)."""
        checker = FileStore(self.root, repair=quarantine)
        damaged: dict[str, int] = {}
        files, records, intact, failed, hist = [], 0, 0, 0, 0
        for p in self._records():
            key = p.stem if p.parent.name == p.stem[:2] else ""   # in the wrong folder: never found
            rec, kind, raw = _judge(p, key)
            if rec is None and kind is None:
                continue                      # removed meanwhile
            records += 1
            if kind is not None:
                checker._set_aside(p, kind, raw)
                damaged[kind] = damaged.get(kind, 0) + 1
                files.append(str(p))
                continue
            intact += 1
            failed += not record_ok(rec)
            npz = checker._path("histories", key, ".npz")
            if npz.exists():
                hist += 1
                if not checker.has_histories(key, rec):     # the record's statistics stay served
                    damaged["histories"] = damaged.get("histories", 0) + 1
                    files.append(str(npz))
        return {"root": str(self.root), "records": records, "intact": intact, "failed": failed,
                "histories": hist, "damaged": damaged, "files": files, "quarantined": quarantine and bool(files)}

    def clear(self) -> int:
        """Remove every record and history and the stale claims; claims of live processes stay
        (those runs are being computed: their records will be written when they finish, and a
        study waiting for them keeps waiting).  Returns the number of records removed."""
        n = len(self._records())
        for sub in ("runs", "histories"):
            shutil.rmtree(self.root / sub, ignore_errors=True)
        for c in self.claims():
            if not c["live"]:
                self._claim_path(c["key"]).unlink(missing_ok=True)
        return n
