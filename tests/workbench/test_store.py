"""The run store: content keys, atomic records, histories, info/clear."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from workbench import cli
from workbench.engine.store import FileStore, run_key

CASE = {"pantograph": {"head": {"mass": 7.2, "damping": 10.0}}, "operation": {"speed_kmh": 250.0}}


def test_key_is_canonical_and_covers_every_field_and_the_version():
    k = run_key(CASE, "v1")
    reordered = {"operation": {"speed_kmh": 250.0}, "pantograph": {"head": {"damping": 10.0, "mass": 7.2}}}
    assert run_key(reordered, "v1") == k                    # key order does not matter
    changed = json.loads(json.dumps(CASE))
    changed["pantograph"]["head"]["damping"] = 10.000001
    assert run_key(changed, "v1") != k                      # any nested value does
    assert run_key(CASE, "v2") != k                         # so does the solver version


def test_put_get_round_trip_atomic_and_histories(tmp_path):
    store = FileStore(tmp_path / "s")
    k = run_key(CASE, "v1")
    assert store.get(k) is None
    hist = {"t": np.linspace(0, 1, 5), "force": np.ones((1, 5))}
    store.put(k, CASE, "v1", {"pantographs": [{"std": 1.5}], "wall_s": 0.1, "histories": hist})
    rec = store.get(k)
    assert rec["case"] == CASE and rec["version"] == "v1" and rec["result"]["pantographs"] == [{"std": 1.5}]
    assert "histories" not in rec["result"] and store.has_histories(k)
    np.testing.assert_array_equal(store.histories(k)["force"], hist["force"])
    assert not list((tmp_path / "s").rglob(".tmp-*"))     # temporary files were moved into place


def test_truncated_record_counts_as_missing(tmp_path):
    store = FileStore(tmp_path)
    k = run_key(CASE, "v1")
    store.put(k, CASE, "v1", {"pantographs": []})
    path = next((tmp_path / "runs").rglob("*.json"))
    path.write_text(path.read_text()[:20])                 # what a non-atomic writer could leave
    assert store.get(k) is None


def test_store_info_and_clear_commands(tmp_path, capsys):
    store = FileStore(tmp_path)
    for i in range(3):
        store.put(run_key({"i": i}, "v1"), {"i": i}, "v1", {"pantographs": []})
    assert cli.main(["store", "info", "--store", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "3 runs" in out and "v1" in out
    assert cli.main(["store", "clear", "--store", str(tmp_path)]) == 0
    assert "removed 3 runs" in capsys.readouterr().out
    assert store.info()["runs"] == 0


def _dead_pid() -> int:
    import subprocess
    import sys

    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def _fake_claim(store: FileStore, key: str, pid: int, host: str, age_s: float = 0.0) -> None:
    import os
    import time

    path = store.root / "claims" / key[:2] / key
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"pid": pid, "host": host, "started": "2026-01-01T00:00:00+00:00"}))
    if age_s:
        os.utime(path, (time.time() - age_s, time.time() - age_s))


def test_failed_records_are_kept_but_never_valid(tmp_path):
    store = FileStore(tmp_path)
    k = run_key(CASE, "v1")
    store.put_failed(k, CASE, "v1", "ValueError: bad geometry")
    rec = store.get(k)
    assert rec["status"] == "failed" and rec["error"] == "ValueError: bad geometry"
    assert store.get_valid(k) is None
    store.put(k, CASE, "v1", {"pantographs": [{"std": 1.0}]})     # a rerun overwrites it
    assert store.get_valid(k)["status"] == "ok"
    # a record written before statuses (and checksums) existed is a valid one
    legacy = store.root / "runs" / k[:2] / f"{k}.json"
    rec = json.loads(legacy.read_text())
    del rec["status"], rec["checksum"]
    legacy.write_text(json.dumps(rec))
    assert store.get_valid(k)["result"]["pantographs"] == [{"std": 1.0}]
    assert store.info()["failed"] == 0


def test_claims_are_exclusive_and_stale_ones_are_taken_over(tmp_path):
    import os
    import socket

    store = FileStore(tmp_path)
    k = [run_key({"i": i}, "v1") for i in range(5)]
    assert store.claim(k[0]) and not store.claim(k[0])           # exclusive, even within one process
    st = store.claim_state(k[0])
    assert st["live"] and st["pid"] == os.getpid() and st["host"] == socket.gethostname()
    store.release(k[0])
    assert store.claim_state(k[0]) is None and store.claim(k[0])
    _fake_claim(store, k[1], _dead_pid(), socket.gethostname())   # a killed study on this host
    _fake_claim(store, k[2], 1, "another-host")                   # a live study elsewhere
    _fake_claim(store, k[3], 1, "another-host", age_s=store.claim_timeout_s + 5)   # silent too long
    _fake_claim(store, k[4], os.getpid(), socket.gethostname())  # our pid, not held: a leftover
    assert [store.claim_state(x)["live"] for x in k[1:]] == [False, True, False, False]
    info = store.info()
    assert (info["claims"], info["claims_live"], info["claims_stale"]) == (5, 2, 3)
    assert store.claim(k[1]) and not store.claim(k[2]) and store.claim(k[3]) and store.claim(k[4])
    store.release(k[2])                                           # not ours: left alone
    assert store.claim_state(k[2])["live"]


def test_store_clear_leaves_live_claims_and_says_so(tmp_path, capsys):
    import socket

    store = FileStore(tmp_path)
    store.put(run_key({"i": 0}, "v1"), {"i": 0}, "v1", {"pantographs": []})
    live, stale = run_key({"i": 1}, "v1"), run_key({"i": 2}, "v1")
    _fake_claim(store, live, 1, "another-host")
    _fake_claim(store, stale, _dead_pid(), socket.gethostname())
    assert cli.main(["store", "info", "--store", str(tmp_path)]) == 0
    assert "claims: 1 runs being computed by another-host:1; 1 stale" in capsys.readouterr().out
    assert cli.main(["store", "clear", "--store", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "removed 1 runs" in out and "1 runs are being computed by running studies (pid 1 on another-host)" in out
    assert store.claim_state(live)["live"] and store.claim_state(stale) is None
    store.put(live, {"i": 1}, "v1", {"pantographs": []})         # the running study still writes its run
    assert store.get_valid(live) is not None


# the keys of three preset cases as computed on 80c1266, before catenary.steady_arm.permitted_uplift
# existed: an optional field left null must leave every stored run's key as it was
PRESET_KEYS = {
    ("en50318-2002", "en50318-2002", 300.0): "2c45ddd3ecba6309212193148dba23835aaf67396b22645f0b2f7fa8e7dce1bf",
    ("datong-xian-like", "dsa380", 350.0): "e32a055551203886db80cf6f1a21fce91354a611a65ffe0caf9efa49b178def1",
    ("metro-rigid", "metro-3mass", 80.0): "622d388b778491c0a4c16d426fc8b9b90067a816d6957ef612177a1b8b5352c8",
}


KEYED_VERSION = "2026.12.15-1"   # the numerics version PRESET_KEYS were computed with


def test_preset_run_keys_unchanged_by_the_optional_fields():
    """The case dump (what the key hashes besides the version) of a case that sets none of the
    optional fields added since (steady_arm.permitted_uplift, operation.realisations, head-mode
    participation) is byte for byte what it was: keyed with the version of then, the keys match."""
    from workbench.config import build_case

    for (cat, pan, v), key in PRESET_KEYS.items():
        over = {"solver.kind": "modal"} if cat == "metro-rigid" else {}
        case = build_case(cat, pan, v, overrides=over)
        assert "permitted_uplift" not in case.model_dump(mode="json")["catenary"].get("steady_arm", {})
        assert "realisations" not in case.model_dump(mode="json")["operation"]
        assert run_key(case.model_dump(mode="json"), KEYED_VERSION) == key, (cat, pan, v)
    set_ = build_case("en50318-2002", "en50318-2002", 300.0, overrides={"catenary.steady_arm.permitted_uplift": 0.2})
    assert set_.model_dump(mode="json")["catenary"]["steady_arm"]["permitted_uplift"] == 0.2
    assert run_key(set_.model_dump(mode="json"), KEYED_VERSION) != PRESET_KEYS[("en50318-2002", "en50318-2002", 300.0)]


# Store keys computed by the tree before the run engine (workbench/engine/, issue 21), with
# solvers.version 2026.12.21-1: a simulate case and the quickstart study's nominal runs (the
# quickstart store filled then is served whole: 30 runs, 30 from the store).
KEYS_BEFORE_THE_ENGINE = {
    "simulate": "e1e7031ccc883e60da83b3178ccf7674f54cb267ab5d236038e7732e83d0ecac",
    250.0: "364a21e5abf7401f54ffba07a0f6f86bac8b3d81fba95b43af88d4538f654e94",
    300.0: "dfe476b0d0990f4b51ce1cfb980ccb0638c38136084b664a78f9265e0b2ece0a",
}


def test_the_engine_keeps_the_run_keys_of_before(tmp_path):
    from solvers.version import NUMERICS_VERSION

    from workbench.config import build_case
    from workbench.engine.job import Job
    from workbench.studies.pipeline import prepare

    if NUMERICS_VERSION != "2026.12.21-1":
        pytest.skip("the numerics version moved: every key moved with it, on purpose")
    case = build_case("en50318-2002", "en50318-2002", 250.0)
    assert Job.of(case, f"simulate:{NUMERICS_VERSION}").key == KEYS_BEFORE_THE_ENGINE["simulate"]
    ctx = prepare(Path(__file__).parents[2] / "studies" / "quickstart.yaml", store=tmp_path, progress=False)
    for v in (250.0, 300.0):
        (job,) = ctx.model.point_jobs({}, v, ctx.runner.version)
        assert job.key == KEYS_BEFORE_THE_ENGINE[v]
