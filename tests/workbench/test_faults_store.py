"""Fault injection for the store and the file inputs (issue 20, items 1, 2, 4): damaged records of
every kind, a store written before checksums existed, a read-only store folder, a full disk,
stale claims and marks, a profile swapped mid-study.  Each test asserts that nothing wrong is
served (results equal a clean run's) and nothing finished is lost (the runs stored before a
fault are served afterwards, not recomputed).  Kill -9, concurrent studies and Dask live in
test_execute.py and the bounded-resources tests."""
from __future__ import annotations

import contextlib
import errno
import json
import os
import shutil
import socket
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from studies_util import runs_table, write_study
from workbench import cli
from workbench.engine import store as store_mod
from workbench.config import shared_inputs
from workbench.config.schema import InputChanged, IrregularityComponent, read_columns
from workbench.engine.execute import execute
from workbench.engine.store import FileStore, run_key
from cases import SMALL_LINE

# 16 runs of a test function (microseconds each): the store, not the model, is under test
MORRIS = {"kind": "morris", "model": {"function": "ishigami"},
          "parameters": [{"path": "x1"}, {"path": "x2"}, {"path": "x3"}], "options": {"trajectories": 4}}


def _run(folder: Path, study: dict = MORRIS, store: Path | None = None, extra=()) -> tuple[int, dict | None]:
    """``python -m workbench run`` in this process (so monkeypatches apply): (exit status, summary)."""
    path = write_study(folder, study)
    rc = cli.main(["run", str(path), "--store", str(store or folder / "store"), "--results",
                   str(folder / "results"), "--quiet", "--no-report", *extra])
    summary = folder / "results" / "study" / "summary.json"
    return rc, json.loads(summary.read_text()) if summary.exists() else None


def _same(a: dict, b: dict, fa: Path, fb: Path) -> None:
    """Two studies gave the same answers: result, nominal, and every run's outputs."""
    assert a["result"] == b["result"] and a["nominal"] == b["nominal"]
    ta, tb = (runs_table(f).drop(columns=["from_store", "wall_s"]) for f in (fa, fb))
    assert ta.equals(tb)


def _records(store: Path) -> list[Path]:
    return sorted((store / "runs").glob("*/*.json"))


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    """A clean run of MORRIS: its folder and summary (the reference every faulty run must equal)."""
    folder = tmp_path_factory.mktemp("clean")
    rc, summary = _run(folder)
    assert rc == 0
    return folder, summary


def _unreadable(path: Path, monkeypatch) -> None:
    """Mode 000; as root (who reads it anyway) the read is made to fail as it would for a user."""
    path.chmod(0)
    try:
        path.read_bytes()
    except PermissionError:
        return
    real = Path.read_bytes

    def read_bytes(self):
        if self == path and path.exists() and stat.S_IMODE(path.stat().st_mode) == 0:
            raise PermissionError(errno.EACCES, "Permission denied", str(self))
        return real(self)

    monkeypatch.setattr(Path, "read_bytes", read_bytes)


def _edit(path: Path, change) -> None:
    rec = json.loads(path.read_text())
    change(rec)
    path.write_text(json.dumps(rec))


DAMAGE = {   # kind -> (how a record is damaged, the kind the store names it)
    "empty list": (lambda p, others, mp: p.write_text("[]"), "shape"),
    "empty object": (lambda p, others, mp: p.write_text("{}"), "shape"),
    "null": (lambda p, others, mp: p.write_text("null"), "shape"),
    "std not a number": (lambda p, others, mp: _edit(p, lambda r: r["result"]["pantographs"][0].update(y="abc")),
                         "shape"),
    "edited value": (lambda p, others, mp: _edit(p, lambda r: r["result"]["pantographs"][0].update(
        y=r["result"]["pantographs"][0]["y"] + 1.0)), "checksum"),
    "another key's record": (lambda p, others, mp: p.write_bytes(others[0].read_bytes()), "key"),
    "truncated": (lambda p, others, mp: p.write_text(p.read_text()[:40]), "unreadable"),
    "mode 000": (lambda p, others, mp: _unreadable(p, mp), "unreadable"),
}


@pytest.mark.parametrize("name", DAMAGE)
def test_each_damaged_record_kind_is_recomputed_counted_and_never_served(name, clean, tmp_path, monkeypatch, capsys):
    """Three damaged records: ``store info`` exit 0 (counts them), ``store verify`` exit 3 (lists
    them by kind), the study exit 0 with the clean store's results, "3 damaged records
    recomputed" in its headline and summary, the three moved to quarantine/, the rest served."""
    damage, kind = DAMAGE[name]
    rc, first = _run(tmp_path)
    assert rc == 0
    recs = _records(tmp_path / "store")
    victims = recs[:3]
    for p in victims:
        damage(p, recs[5:], monkeypatch)
    capsys.readouterr()
    store = str(tmp_path / "store")
    assert cli.main(["store", "info", "--store", store]) == 0
    assert f"3 damaged records ({kind} 3)" in capsys.readouterr().out
    assert cli.main(["store", "verify", "--store", store, "--json"]) == 3
    rep = json.loads(capsys.readouterr().out)
    assert rep["damaged"] == {kind: 3} and sorted(rep["files"]) == sorted(map(str, victims))

    rc, again = _run(tmp_path)
    out = capsys.readouterr().out
    assert rc == 0
    _same(again, clean[1], tmp_path, clean[0])                           # nothing wrong served
    assert again["provenance"]["damaged_records"]["count"] == 3
    assert again["provenance"]["damaged_records"]["by_kind"] == {kind: 3}
    assert f"3 damaged records recomputed ({kind} 3)" in out
    assert again["provenance"]["computed"] == 3                          # only those: the rest served
    assert again["provenance"]["store_hits"] == first["provenance"]["runs"] - 3
    assert len(list((tmp_path / "store" / "quarantine" / kind).iterdir())) == 3
    monkeypatch.undo()
    assert cli.main(["store", "verify", "--store", store]) == 0              # clean again


def test_a_store_written_before_checksums_is_served_not_recomputed(clean, tmp_path, capsys):
    """Records in the old format (no checksum, no status) are served as they are: their shape and
    key are checked, not their content (docs/STUDIES.md) -- no mass recomputation."""
    rc, first = _run(tmp_path)
    assert rc == 0
    for p in _records(tmp_path / "store"):
        _edit(p, lambda r: [r.pop("checksum"), r.pop("status")])
    assert cli.main(["store", "verify", "--store", str(tmp_path / "store")]) == 0
    rc, again = _run(tmp_path)
    assert rc == 0 and again["provenance"]["computed"] == 0
    assert again["provenance"]["store_hits"] == first["provenance"]["runs"]
    assert again["provenance"]["damaged_records"]["count"] == 0
    _same(again, clean[1], tmp_path, clean[0])
    # and such a record moved under another key is still caught (its key is checked)
    recs = _records(tmp_path / "store")
    recs[0].write_bytes(recs[1].read_bytes())
    assert FileStore(tmp_path / "store").get(recs[0].stem) is None


def test_the_run_key_of_existing_runs_is_unchanged():
    """The record format changed, not the key: run_key is the formula of the code before this
    change (workbench/store.py at c3d1b60), so existing stores keep their hits."""
    import hashlib

    cases = [{"pantograph": {"head": {"mass": 7.2, "damping": 10.0}}, "operation": {"speed_kmh": 250.0}},
             {"function": "ishigami", "inputs": {"x1": 0.5}, "speed_kmh": 0.0, "options": {}}]
    for case in cases:
        old = hashlib.sha256((json.dumps(case, sort_keys=True, separators=(",", ":"), allow_nan=True)
                              + "\n" + "v1").encode()).hexdigest()
        assert run_key(case, "v1") == old


# --------------------------------------------------------------------------- histories
class _HistoryRunner:
    """A runner with time histories (as the simulator's nominal runs): cheap and deterministic."""
    version = "hist:1"

    def run(self, job, histories):
        case = job.case
        t = np.linspace(0.0, 1.0, 50)
        out = {"pantographs": [{"std": float(case["i"]) + 0.5}]}
        if histories:
            out["histories"] = {"t": t, "force": np.sin(t * (case["i"] + 1))[None, :]}
        return out


def test_damaged_histories_are_recomputed_and_never_served(tmp_path, capsys):
    """Garbage in an ``.npz``, a flipped byte, and a garbage ``.npz`` of an old-format record
    (no checksum: it must fail to load): each is set aside and recomputed; the histories then
    served are the clean ones."""
    cases = [{"i": i} for i in range(5)]
    root = tmp_path / "store"
    first = execute(cases, _HistoryRunner(), FileStore(root), histories=True, progress=False)
    clean = {o.key: FileStore(root).histories(o.key) for o in first}
    npz = [FileStore(root)._path("histories", o.key, ".npz") for o in first]
    npz[0].write_bytes(b"not a zip file at all")
    raw = bytearray(npz[1].read_bytes())
    raw[len(raw) // 2] ^= 0xFF
    npz[1].write_bytes(bytes(raw))
    legacy = FileStore(root)._path("runs", first[2].key, ".json")
    _edit(legacy, lambda r: [r.pop("checksum"), r.pop("histories_sha256")])
    npz[2].write_bytes(b"PK\x03\x04garbage")
    assert cli.main(["store", "info", "--store", str(root)]) == 0
    assert cli.main(["store", "verify", "--store", str(root)]) == 3
    assert "3 damaged: histories 3" in capsys.readouterr().out
    store = FileStore(root)
    again = execute(cases, _HistoryRunner(), store, histories=True, progress=False)
    assert [o.from_store for o in again] == [False, False, False, True, True]
    assert store.damage_summary()["by_kind"] == {"histories": 3}
    for o in again:
        h = store.histories(o.key)
        assert all(np.array_equal(h[k], clean[o.key][k]) for k in clean[o.key])
    assert cli.main(["store", "verify", "--store", str(root)]) == 0


def test_a_dry_run_counts_damage_as_missing_and_moves_nothing(tmp_path, capsys):
    rc, first = _run(tmp_path)
    victim = _records(tmp_path / "store")[0]
    victim.write_text("[]")
    path = write_study(tmp_path, MORRIS)
    assert cli.main(["run", str(path), "--store", str(tmp_path / "store"), "--dry-run"]) == 0
    import re

    planned, have = map(int, re.search(r"\((\d+) distinct\), (\d+) already in the store", capsys.readouterr().out).groups())
    assert have == planned - 1                     # the damaged record counts as missing
    assert victim.read_text() == "[]" and not (tmp_path / "store" / "quarantine").exists()


# --------------------------------------------------------------------------- leftovers
def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_claims_and_marks_are_cleaned_when_a_study_ends(tmp_path, capsys):
    """What a killed study leaves (claims of a dead pid, one not refreshed for the timeout, the
    marks of its dead pool) is gone after the next study; a live study's claim and mark stay."""
    rc, _ = _run(tmp_path)
    root = tmp_path / "store"
    store = FileStore(root)
    keys = [p.stem for p in _records(root)]
    dead = _dead_pid()

    def fake_claim(key, pid, host, age_s=0.0):
        path = root / "claims" / key[:2] / key
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"pid": pid, "host": host, "started": "2026-01-01T00:00:00+00:00"}))
        if age_s:
            os.utime(path, (path.stat().st_mtime - age_s,) * 2)

    host = socket.gethostname()
    for k in keys[:4]:                                   # stored by a study killed before releasing them
        fake_claim(k, dead, host)
    fake_claim(keys[4], 1, "another-host", age_s=store.claim_timeout_s + 5)   # silent too long
    fake_claim("f" * 64, 1, "another-host")                                  # a live study elsewhere
    (root / "running").mkdir()
    (root / "running" / keys[5]).write_text(f"at {keys[5]}\n{host} {dead}")      # a dead study's pool
    (root / "running" / keys[6]).write_text(f"at {keys[6]}\n{host} {os.getppid()}")   # a live one's
    old = root / "running" / keys[7]
    old.write_text("batch")                                                    # old format, long silent
    os.utime(old, (old.stat().st_mtime - store.claim_timeout_s - 5,) * 2)
    capsys.readouterr()
    assert cli.main(["store", "info", "--store", str(root)]) == 0
    assert "5 stale" in capsys.readouterr().out
    rc, again = _run(tmp_path)
    assert rc == 0 and again["provenance"]["computed"] == 0
    info = store.info()
    assert (info["claims"], info["claims_stale"]) == (1, 0)
    assert sorted(p.name for p in (root / "running").iterdir()) == [keys[6]]
    assert store.read_mark(keys[6]) == f"at {keys[6]}"             # the owner line is not part of the text


# --------------------------------------------------------------------------- the environment's faults
def _can_mount() -> bool:
    """Whether this process may mount (root with the capability, e.g. not in a locked container)."""
    if os.geteuid() != 0 or not shutil.which("mount"):
        return False
    probe = Path(__import__("tempfile").mkdtemp(prefix="wb-mount-probe-"))
    try:
        ok = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(probe)],
                            capture_output=True).returncode == 0
        if ok:
            subprocess.run(["umount", str(probe)], check=True)
        return ok
    finally:
        probe.rmdir()


@contextlib.contextmanager
def _read_only(folder: Path):
    """``folder`` and everything under it read-only: its modes for a user; for root, whom modes do
    not stop, a read-only bind mount (the caller skips when neither can be had)."""
    if os.geteuid() != 0:
        dirs = [folder, *[p for p in folder.rglob("*") if p.is_dir()]]
        for d in dirs:
            d.chmod(0o555)
        try:
            yield
        finally:
            for d in dirs:
                d.chmod(0o755)
        return
    subprocess.run(["mount", "--bind", str(folder), str(folder)], check=True)
    try:
        subprocess.run(["mount", "-o", "remount,bind,ro", str(folder)], check=True)
        yield
    finally:
        subprocess.run(["umount", str(folder)], check=True)


def _after_runs(monkeypatch, n: int, fault) -> None:
    """A runner hook: ``fault()`` once, right after the ``n``-th run of the test function."""
    from workbench.studies import model

    real, calls = model.FunctionRunner.run, []

    def run(self, case, histories):
        out = real(self, case, histories)
        calls.append(1)
        if len(calls) == n:
            fault()
        return out

    monkeypatch.setattr(model.FunctionRunner, "run", run)


def _finished_runs_kept(folder: Path, stored: set[str], clean, capsys) -> None:
    """After the fault is gone: every record stored before it is intact and served (not
    recomputed), and the study's answers are the clean run's."""
    assert cli.main(["store", "verify", "--store", str(folder / "store")]) == 0
    rc, again = _run(folder)
    assert rc == 0 and again["provenance"]["damaged_records"]["count"] == 0
    assert again["provenance"]["store_hits"] >= len(stored) > 0
    assert again["provenance"]["computed"] == clean[1]["provenance"]["computed"] - len(stored)
    _same(again, clean[1], folder, clean[0])
    capsys.readouterr()


@pytest.mark.parametrize("sub", ["runs", "claims"])
def test_a_read_only_store_folder_is_exit_4_naming_it_and_keeps_the_finished_runs(sub, clean, tmp_path,
                                                                                  monkeypatch, capsys):
    if os.geteuid() == 0 and not _can_mount():
        pytest.skip("root without mount: no way to make a folder read-only for this process")
    stack = contextlib.ExitStack()
    _after_runs(monkeypatch, 6, lambda: stack.enter_context(_read_only(tmp_path / "store" / sub)))
    with stack:
        rc, summary = _run(tmp_path)
        err = capsys.readouterr().err.strip()
        stored = {p.stem for p in _records(tmp_path / "store")}
        assert rc == 4 and summary is None, err
        assert len(err.splitlines()) == 1 and "Traceback" not in err and "internal error" not in err, err
        assert err.startswith("error: ") and str(tmp_path / "store" / sub) in err, err
        assert "finished so far are kept in the store" in err
    monkeypatch.undo()
    assert 5 <= len(stored) <= 6
    _finished_runs_kept(tmp_path, stored, clean, capsys)


class _FullDisk:
    """``os`` as workbench/store.py sees it, with a disk that fills up: once ``armed``, every
    write through ``os.fdopen`` fails with ENOSPC (naming no file, as write(2) does)."""

    def __init__(self):
        self.armed = False

    def __getattr__(self, name):
        return getattr(os, name)

    def fdopen(self, fd, *args, **kw):
        fh = os.fdopen(fd, *args, **kw)
        if not self.armed:
            return fh

        class Full:
            def __enter__(self):
                return self

            def __exit__(self, *exc):
                fh.close()

            def write(self, data):
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

            def close(self):
                fh.close()
        return Full()


def test_a_full_disk_is_exit_4_naming_the_file_and_keeps_the_finished_runs(clean, tmp_path, monkeypatch, capsys):
    """Emulated (portable): the store's writes start failing with ENOSPC mid-study."""
    disk = _FullDisk()
    monkeypatch.setattr(store_mod, "os", disk)
    _after_runs(monkeypatch, 6, lambda: setattr(disk, "armed", True))
    rc, summary = _run(tmp_path)
    err = capsys.readouterr().err.strip()
    assert rc == 4 and summary is None, err
    assert len(err.splitlines()) == 1 and "No space left on device" in err and "ENOSPC" in err, err
    assert str(tmp_path / "store" / "runs") in err and ".tmp-" not in err, err
    assert not list((tmp_path / "store").rglob(".tmp-*"))       # no temporary file left behind
    stored = {p.stem for p in _records(tmp_path / "store")}
    monkeypatch.undo()
    assert len(stored) == 5                                      # the sixth failed to be written
    _finished_runs_kept(tmp_path, stored, clean, capsys)


def test_a_really_full_disk(clean, tmp_path, capsys):
    """The store on a 48 kB tmpfs (where this process may mount one; else skipped): it fills
    mid-study; exit 4 naming the file; grown to 1 MB, the rerun serves every record written."""
    if not _can_mount():
        pytest.skip("cannot mount a tmpfs here (needs root with the capability)")
    disk = tmp_path / "store"
    disk.mkdir()
    subprocess.run(["mount", "-t", "tmpfs", "-o", "size=48k", "tmpfs", str(disk)], check=True)
    try:
        rc, summary = _run(tmp_path)
        err = capsys.readouterr().err.strip()
        assert rc == 4 and summary is None, err
        assert len(err.splitlines()) == 1 and "No space left on device" in err and str(disk) in err, err
        stored = {p.stem for p in _records(disk) if FileStore(disk).get(p.stem) is not None}
        assert len(stored) == len(_records(disk))                 # whatever was written is intact
        subprocess.run(["mount", "-o", "remount,size=1m", str(disk)], check=True)
        _finished_runs_kept(tmp_path, stored, clean, capsys)
    finally:
        subprocess.run(["umount", str(disk)], check=True)


# --------------------------------------------------------------------------- a file swapped mid-study
def _forget_files() -> None:
    """What a fresh worker process knows of the file inputs: nothing (both in-process caches)."""
    read_columns.cache_clear()
    shared_inputs.columns.cache_clear()


def _profile(path: Path, amplitude: float, length: float = 90.0) -> None:
    x = np.arange(0.0, length + 1e-9, 0.5)
    np.savetxt(path, np.column_stack([x, amplitude * np.cos(2 * np.pi * x / 12.0)]), delimiter=",",
               header="x,dz", comments="")


class _ProfileRunner:
    """Reads the profile the way a simulation worker does (the case's component validated again,
    then ``columns()``), and returns a statistic of it: a test-function-like stand-in for the
    simulator, cheap enough to run in the fast suite."""
    version = "profile:1"

    def __init__(self, hook=None):
        self.hook, self.calls = hook, 0

    def run(self, job, histories):
        case = job.case
        self.calls += 1
        if self.hook:
            self.hook(self.calls)
        x, dz = IrregularityComponent.model_validate(case["irregularity"]).columns()
        return {"pantographs": [{"dz_max": max(dz), "dz_sum": sum(dz) + case["i"]}]}


def _profile_cases(path: Path, n: int = 4) -> list[dict]:
    comp = IrregularityComponent.model_validate({"kind": "profile", "file": str(path)}).model_dump()
    return [{"i": i, "irregularity": comp} for i in range(n)]


def test_a_profile_swapped_mid_study_and_restored_reruns_to_the_clean_results(tmp_path):
    """The study reads (and hashes) the profile; it is replaced before run 3 and restored before
    run 4 (each run as in a fresh worker process, no cached content).  Run 3 fails with one line
    naming the file and is stored as failed, never under the old content's key; the rerun
    computes it and equals a clean run."""
    wire, other = tmp_path / "wire.csv", tmp_path / "other.csv"
    _profile(wire, 0.003)
    _profile(other, 0.010)
    original = wire.read_bytes()
    cases = _profile_cases(wire)
    clean = execute(cases, _ProfileRunner(), FileStore(tmp_path / "clean"), progress=False)

    def hook(call):
        _forget_files()                 # as a fresh worker process: nothing cached
        if call == 3:
            wire.write_bytes(other.read_bytes())
        elif call == 4:
            wire.write_bytes(original)

    store = FileStore(tmp_path / "store")
    swapped = execute(cases, _ProfileRunner(hook), store, progress=False)
    assert [o.error is None for o in swapped] == [True, True, False, True]
    err = swapped[2].error
    assert err.startswith("InputChanged: ") and str(wire) in err and "changed after the study read it" in err
    assert len(err.splitlines()) == 1
    assert store.get(swapped[2].key)["status"] == "failed"       # kept for diagnosis, never served
    for o, c in zip(swapped, clean):                              # every stored result is the clean one
        if o.error is None:
            assert o.result["pantographs"] == c.result["pantographs"]
    _forget_files()
    rerun = execute(cases, _ProfileRunner(), store, progress=False)
    assert [o.from_store for o in rerun] == [True, True, False, True]
    assert [o.result["pantographs"] for o in rerun] == [c.result["pantographs"] for c in clean]


def test_a_profile_swapped_after_the_study_read_it_fails_in_worker_processes(tmp_path):
    """Local worker processes (``--jobs 2``) read the file again: swapped after the cases were
    built, every run fails naming it; the study read again (new digest, new keys) computes
    from the new content, and no key of the old content holds a result of the new."""
    wire = tmp_path / "wire.csv"
    _profile(wire, 0.003)
    cases = _profile_cases(wire)
    _profile(wire, 0.010)
    store = FileStore(tmp_path / "store")
    out = execute(cases, _ProfileRunner(), store, jobs=2, progress=False)
    assert all(o.error and "InputChanged" in o.error and str(wire) in o.error for o in out)
    assert all(store.get_valid(o.key) is None for o in out)
    new = execute(_profile_cases(wire), _ProfileRunner(), store, jobs=2, progress=False)
    assert all(o.error is None for o in new) and not {o.key for o in new} & {o.key for o in out}
    assert new[0].result["pantographs"][0]["dz_max"] == pytest.approx(0.010)


def test_a_case_keeps_its_digest_and_a_stale_one_is_one_line_exit_2(tmp_path, capsys):
    """Validated again (as a worker does), a case keeps the digest it was read with; a file that no
    longer matches it is ``InputChanged``, which the command line reports as bad input."""
    wire = tmp_path / "wire.csv"
    _profile(wire, 0.003)
    comp = IrregularityComponent.model_validate({"kind": "profile", "file": str(wire)})
    _profile(wire, 0.004)
    again = IrregularityComponent.model_validate(comp.model_dump())
    assert again.digest == comp.digest
    _forget_files()
    with pytest.raises(InputChanged, match="wire.csv"):
        again.columns()
    line = f"catenary.irregularity=[{{kind: profile, file: {wire}, digest: {comp.digest}}}]"
    rc = cli.main(["simulate", "--catenary", "en50318-2002", "--pantograph", "en50318-2002", "--speed", "250",
                   "--set", line])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and err.startswith("error: ") and str(wire) in err, err


@pytest.mark.slow
def test_a_profile_swapped_mid_simulation_study_and_restored_reruns_to_a_clean_run(tmp_path, monkeypatch, capsys):
    """The issue's must-show with the simulator: an OAT study on a profile (3 runs, one catenary
    each); the profile is replaced for the second run and restored for the third.  The study
    exits 3 naming the file for that run; no stored result differs from a clean store's under
    the same key; the rerun computes that run only and its results equal the clean run's."""
    from workbench.studies import model

    wire, other = tmp_path / "wire.csv", tmp_path / "other.csv"
    _profile(wire, 0.003)
    _profile(other, 0.010)
    original = wire.read_bytes()
    study = {"kind": "oat", "speeds_kmh": [250],
             "model": {"catenary": SMALL_LINE, "pantograph": "en50318-2002", "overrides": {
                 "solver.time_step": 2e-3, "solver.element_length": 1.0,
                 "catenary.irregularity": [{"kind": "profile", "file": str(wire)}]}},
             "parameters": [{"path": "catenary.contact_wire.tension"}]}
    (tmp_path / "clean").mkdir()
    (tmp_path / "swapped").mkdir()
    rc, clean = _run(tmp_path / "clean", study)
    assert rc == 0 and clean["provenance"]["computed"] == 3

    real, calls = model.SimulationRunner.run, []

    def run(self, case, histories):
        calls.append(1)
        _forget_files()                   # as a fresh worker process
        if len(calls) == 2:
            wire.write_bytes(other.read_bytes())
        elif len(calls) == 3:
            wire.write_bytes(original)
        return real(self, case, histories)

    monkeypatch.setattr(model.SimulationRunner, "run", run)
    rc, swapped = _run(tmp_path / "swapped", study)
    assert rc == 3 and swapped["failed_runs"]["count"] == 1
    failed = json.loads((tmp_path / "swapped" / "results" / "study" / "failed_runs.json").read_text())
    assert "InputChanged" in failed[0]["error"] and str(wire) in failed[0]["error"]
    monkeypatch.undo()
    cstore, sstore = FileStore(tmp_path / "clean" / "store"), FileStore(tmp_path / "swapped" / "store")
    for p in _records(sstore.root):                   # nothing wrong is stored under any key
        rec = sstore.get(p.stem)
        if rec["status"] == "ok":
            assert rec["result"]["pantographs"] == cstore.get(p.stem)["result"]["pantographs"]
    _forget_files()
    rc, again = _run(tmp_path / "swapped", study)
    assert rc == 0 and again["provenance"]["computed"] == 1
    _same(again, clean, tmp_path / "swapped", tmp_path / "clean")


def test_checksums_cover_the_content_not_the_layout(tmp_path):
    """A record re-serialised (indented, keys reordered) with the same content is intact; one byte of
    a value changed is not; a record whose key is not its case's is never written."""
    store = FileStore(tmp_path)
    case = {"i": 1, "x": [0.1, 0.2]}
    k = run_key(case, "v1")
    store.put(k, case, "v1", {"pantographs": [{"std": 1.25, "max": 3}], "wall_s": 0.5})
    path = store._path("runs", k, ".json")
    rec = json.loads(path.read_text())
    path.write_text(json.dumps(dict(reversed(list(rec.items()))), indent=2))
    assert store.get_valid(k)["result"]["pantographs"] == [{"std": 1.25, "max": 3}]
    path.write_text(path.read_text().replace("1.25", "1.26"))
    assert store.get(k) is None and store.damaged == {path.name: "checksum"}
    with pytest.raises(ValueError, match="key"):
        store.put(run_key({"i": 2}, "v1"), case, "v1", {"pantographs": []})


def test_store_info_never_fails_on_damaged_claims_or_marks(tmp_path, monkeypatch, capsys):
    """Claims and marks of the wrong shape or unreadable: ``store info`` and ``store verify`` exit 0,
    and the next study takes such claims over once they are stale."""
    rc, _ = _run(tmp_path)
    root = tmp_path / "store"
    keys = [p.stem for p in _records(root)]
    for k, text in zip(keys, ["[]", "null", '{"pid": "abc", "host": 3}', "\x00\xff"]):
        path = root / "claims" / k[:2] / k
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        os.utime(path, (path.stat().st_mtime - 60,) * 2)       # older than a claim being written
    (root / "running").mkdir(exist_ok=True)
    (root / "running" / keys[5]).write_text("")
    unreadable = root / "claims" / keys[6][:2] / keys[6]
    unreadable.parent.mkdir(parents=True, exist_ok=True)
    unreadable.write_text("{}")
    os.utime(unreadable, (unreadable.stat().st_mtime - 60,) * 2)
    _unreadable(unreadable, monkeypatch)
    capsys.readouterr()
    assert cli.main(["store", "info", "--store", str(root)]) == 0
    assert "claims: 0 runs being computed; 5 stale" in capsys.readouterr().out
    assert cli.main(["store", "verify", "--store", str(root)]) == 0
    for k in keys[:4]:                                         # records gone: their runs are claimed anew
        (root / "runs" / k[:2] / f"{k}.json").unlink(missing_ok=True)
    rc, again = _run(tmp_path)
    assert rc == 0 and again["provenance"]["computed"] == 4
    assert FileStore(root).info()["claims"] == 0


def test_a_base_motion_history_is_pinned_too(tmp_path):
    from workbench.config.schema import BaseMotionComponent

    hist = tmp_path / "z.csv"
    hist.write_text("t,z\n0,0\n10,0.001\n")
    comp = BaseMotionComponent.model_validate({"kind": "history", "file": str(hist)})
    hist.write_text("t,z\n0,0\n10,0.002\n")
    _forget_files()
    with pytest.raises(InputChanged, match="z.csv"):
        BaseMotionComponent.model_validate(comp.model_dump()).columns()


def test_a_study_keys_every_design_point_on_the_content_it_read_first(tmp_path):
    """Design points built after the profile was edited (a GA's later generation) still carry
    the digest the study read first, so they fail instead of being computed from other data."""
    from workbench.studies.model import SimulationModel
    from workbench.studies.spec import Study

    wire = tmp_path / "wire.csv"
    _profile(wire, 0.003)
    study = Study.model_validate({
        "schema": 1, "kind": "oat", "name": "pin", "speeds_kmh": [250],
        "model": {"catenary": SMALL_LINE, "pantograph": "en50318-2002",
                  "overrides": {"catenary.irregularity": [{"kind": "profile", "file": str(wire)}]}},
        "parameters": [{"path": "catenary.contact_wire.tension"}]})
    m = SimulationModel(study, "study.yaml", tmp_path)
    first = m.point_case({}, 250)["catenary"]["irregularity"][0]["digest"]
    _profile(wire, 0.010)
    later = m.point_case({"catenary.contact_wire.tension": 21000.0}, 250)
    assert later["catenary"]["irregularity"][0]["digest"] == first
    _forget_files()
    with pytest.raises(InputChanged):
        IrregularityComponent.model_validate(later["catenary"]["irregularity"][0]).columns()


@pytest.mark.slow
def test_a_study_killed_with_its_pool_leaves_nothing_after_the_resume(tmp_path):
    """kill -9 of a ``--jobs 2`` study and its workers leaves claims and ``running/`` marks; the
    resumed study serves every finished run, gives the clean answers, and leaves no claim or
    mark behind (``store info``: nothing stale)."""
    import signal
    import time

    psutil = pytest.importorskip("psutil")
    study = {**MORRIS, "model": {"function": "ishigami", "options": {"sleep_s": 0.05}},
             "options": {"trajectories": 6}}
    (tmp_path / "clean").mkdir()
    (tmp_path / "killed").mkdir()
    rc, clean = _run(tmp_path / "clean", study)
    assert rc == 0
    folder = tmp_path / "killed"
    path = write_study(folder, study)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__file__).parents[2]), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-m", "workbench", "run", str(path), "--store", str(folder / "store"),
                             "--results", str(folder / "results"), "--quiet", "--no-report", "--jobs", "2"],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while len(_records(folder / "store")) < 6 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.01)
    family = psutil.Process(proc.pid).children(recursive=True)
    os.kill(proc.pid, signal.SIGKILL)
    for child in family:
        with contextlib.suppress(psutil.NoSuchProcess):
            child.kill()
    proc.wait()
    psutil.wait_procs(family, timeout=10)
    root = folder / "store"
    stored = {p.stem for p in _records(root)}
    left = len(FileStore(root).claims()) + len(list((root / "running").glob("*")))
    assert left > 0 and len(stored) < clean["provenance"]["computed"]    # killed mid-way, leftovers there
    rc, resumed = _run(folder, study)
    assert rc == 0 and resumed["provenance"]["store_hits"] >= len(stored)
    _same(resumed, clean, folder, tmp_path / "clean")
    info = FileStore(root).info()
    assert info["claims"] == 0 and not list((root / "running").glob("*")), info
