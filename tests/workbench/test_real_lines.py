"""Real-line inputs as schema fields: contact-wire irregularity, car-body motion, head modes --
from the command line and YAML files to the solvers, their paths into lists, their errors,
and the consistency checks on the EN 50318:2002 line (docs/VALIDATION.md, "Real lines")."""
from __future__ import annotations

import json

import numpy as np
import pytest

from studies_util import assert_one_line_error
from workbench import cli
from workbench.engine import solvers
from workbench.config import ConfigError, build_case, check_path, get_path
from workbench.config.load import field_info, set_path, value_kind
from cases import COARSE_STEPS, SMALL_LINE

SIM250 = ["simulate", "--catenary", "en50318-2002", "--pantograph", "en50318-2002", "--speed", "250", "--json"]
HARMONIC = "catenary.irregularity=[{kind: harmonic, amplitude: 0.003, wavelength: 12.0}]"


def _std(capsys, argv) -> float:
    assert cli.main(argv) == 0
    return json.loads(capsys.readouterr().out)["pantographs"][0]["std"]


@pytest.fixture(scope="module")
def en50318_sigma():
    """sigma of EN 50318:2002 at 250 km/h, FE and modal, nominal and with the 3 mm / 12 m harmonic."""
    out = {}
    for solver in ("fe", "modal"):
        for name, over in (("nominal", {}), ("harmonic", {"catenary.irregularity": [
                {"kind": "harmonic", "amplitude": 0.003, "wavelength": 12.0}]})):
            case = build_case("en50318-2002", "en50318-2002", 250.0, overrides={"solver.kind": solver, **over})
            out[solver, name] = solvers.run_case(case)["pantographs"][0]["std"]
    return out


def test_harmonic_irregularity_from_the_command_line_moves_sigma(capsys, en50318_sigma):
    """The issue's must-show: simulate --json --set 'catenary.irregularity=[...]' on EN 50318:2002
    at 250 km/h moves sigma by more than 5 % (measured: 27.95 -> 30.29 N, +8.4 %)."""
    nominal = _std(capsys, SIM250)
    irregular = _std(capsys, [*SIM250, "--set", HARMONIC])
    assert nominal == en50318_sigma["fe", "nominal"] and irregular == en50318_sigma["fe", "harmonic"]
    assert abs(irregular / nominal - 1) > 0.05


def test_fe_and_modal_agree_with_irregularity_on(en50318_sigma):
    """Within 1 % sigma. Nominal, the two solvers differ by the modal truncation at 80 Hz and its
    static correction (docs/VALIDATION_MODAL.md: well under 1 % on this line); the irregularity
    enters both kernels identically (the same dz array in the same gap), and a 12 m wavelength
    at 69.4 m/s is 5.8 Hz, far inside the modal band, so it adds no truncation error of its own."""
    fe, mo = en50318_sigma["fe", "harmonic"], en50318_sigma["modal", "harmonic"]
    assert mo == pytest.approx(fe, rel=0.01)


def test_harmonic_equals_the_same_sinusoid_as_a_profile_csv(tmp_path):
    """A profile sampled every 2 cm, linearly interpolated: the interpolation error of a sinusoid
    of wavelength 12 m is at most a (pi h / lambda)^2 / 2 = 1.4e-5 a (h = 2 cm) -- 4e-8 m for
    a = 3 mm, 2e-3 N through the 5e4 N/m contact, and the linear response carries it no
    further than ~1e-4 of the irregularity's own effect on the force -- so the raw forces agree
    to 1e-3 of that effect, and sigma to 1e-4 relative (both asserted with those bounds).
    The file sits next to a catenary YAML that names it by a relative path."""
    x = np.arange(0.0, 90.0 + 1e-9, 0.02)
    np.savetxt(tmp_path / "wire.csv", np.column_stack([x, 0.003 * np.cos(2 * np.pi * x / 12.0 + 0.4)]),
               delimiter=",", header="x,dz", comments="")
    cat = dict(SMALL_LINE, irregularity=[{"kind": "profile", "file": "wire.csv"}])
    (tmp_path / "line.yaml").write_text(json.dumps(cat))
    harmonic = build_case(SMALL_LINE, "en50318-2002", 250.0, overrides={**COARSE_STEPS, "catenary.irregularity": [
        {"kind": "harmonic", "amplitude": 0.003, "wavelength": 12.0, "phase": 0.4}]})
    profile = build_case(str(tmp_path / "line.yaml"), "en50318-2002", 250.0, overrides=COARSE_STEPS)
    assert profile.catenary.irregularity[0].file == str(tmp_path / "wire.csv")
    nominal = solvers.solve(build_case(SMALL_LINE, "en50318-2002", 250.0, overrides=COARSE_STEPS))
    rh, rp = solvers.solve(harmonic), solvers.solve(profile)
    effect = np.max(np.abs(rh.force - nominal.force))
    assert effect > 10.0                          # the comparison is not between two nominal runs
    assert np.max(np.abs(rp.force - rh.force)) < 1e-3 * effect
    assert rp.stats[0]["std"] == pytest.approx(rh.stats[0]["std"], rel=1e-4)


def test_zero_amplitudes_are_the_nominal_run_bit_for_bit():
    base = build_case(SMALL_LINE, "en50318-2002", 250.0, overrides=COARSE_STEPS)
    zero = build_case(SMALL_LINE, "en50318-2002", 250.0, overrides={
        **COARSE_STEPS, "catenary.irregularity": [{"kind": "harmonic", "amplitude": 0.0, "wavelength": 12.0},
                                            {"kind": "random", "rms": 0.0, "wavelength_min": 2.0,
                                             "wavelength_max": 50.0}],
        "pantograph.base_motion": [{"kind": "harmonic", "amplitude": 0.0, "frequency": 1.5}]})
    a, b = solvers.solve(base), solvers.solve(zero)
    assert np.array_equal(a.force, b.force) and np.array_equal(a.height, b.height)


def test_rvpcp_counts_the_irregularity_in_the_fe_and_modal_paths():
    """RVPCP is the range of the contact point's height, the wire's position plus dz(x) it
    follows (the exact bound and the stiff-line value: tests/solvers/test_solver_lines.py), in
    the FE run, the modal run alone and the modal batch (``engine.solvers.run_jobs``, bit for bit
    the run alone); without an irregularity it is the wire's own range."""
    a, wavelength = 0.003, 12.0
    harmonic = {"catenary.irregularity": [{"kind": "harmonic", "amplitude": a, "wavelength": wavelength}]}
    for solver in ("fe", "modal"):
        over = {**COARSE_STEPS, "solver.kind": solver}
        nominal = build_case(SMALL_LINE, "en50318-2002", 250.0, overrides=over)
        irregular = build_case(SMALL_LINE, "en50318-2002", 250.0, overrides={**over, **harmonic})
        ranges = []
        for case in (nominal, irregular):
            res = solvers.solve(case)
            sel = (res.x[0] >= res.window[0]) & (res.x[0] <= res.window[1])
            point = res.height[0, sel]
            if case is irregular:
                point = point + a * np.cos(2 * np.pi * res.x[0, sel] / wavelength)
            ranges.append(1e3 * float(np.max(point) - np.min(point)))
            assert res.stats[0]["rvpcp_mm"] == ranges[-1]
        batched = solvers.run_jobs([nominal, irregular])
        assert [b["pantographs"][0]["rvpcp_mm"] for b in batched] == ranges


def test_nominal_case_dumps_as_before():
    """Empty lists leave the dump: a case without the new inputs keeps its run key."""
    d = build_case("en50318-2002", "en50318-2002", 250.0).model_dump(mode="json")
    assert "irregularity" not in d["catenary"] and "base_motion" not in d["pantograph"]
    assert "modes" not in d["pantograph"]["head"]


def test_head_mode_participation_enters_the_case_only_when_set():
    """A head mode's ``participation`` (null = 1) leaves the dump while unset: the preset with
    head modes keeps its run key (the literal: computed before the field existed); set, it is
    in the dump, the key, and the solver's mode tuple."""
    from workbench.config.convert import pantograph_params
    from workbench.engine.store import run_key

    case = build_case("metro-rigid", "metro-3mass-flexible-head", 60.0)
    assert all("participation" not in m for m in case.model_dump(mode="json")["pantograph"]["head"]["modes"])
    assert run_key(case.model_dump(mode="json"), "2026.12.15-1") == \
        "b1b0ed26ff430613ba88b9238ad551d7731664a2b09523890ecfb82b9188f3d1"
    assert all(len(m) == 3 for m in pantograph_params(case.pantograph, 60.0).head_modes)
    beam = build_case("metro-rigid", "metro-3mass-flexible-head", 60.0,
                      overrides={"pantograph.head.modes.0.participation": 4 / np.pi})
    assert beam.model_dump(mode="json")["pantograph"]["head"]["modes"][0]["participation"] == 4 / np.pi
    assert run_key(beam.model_dump(mode="json"), "v") != run_key(case.model_dump(mode="json"), "v")
    assert pantograph_params(beam.pantograph, 60.0).head_modes[0] == (116.0, 1.5, 0.01, 4 / np.pi)


def test_base_motion_and_head_modes_change_the_run():
    base = solvers.run_case(build_case(SMALL_LINE, "en50318-2002", 250.0, overrides=COARSE_STEPS))["pantographs"][0]["std"]
    moved = solvers.run_case(build_case(SMALL_LINE, "en50318-2002", 250.0, overrides={
        **COARSE_STEPS, "pantograph.base_motion": [{"kind": "random", "rms": 0.005, "frequency_min": 0.5,
                                              "frequency_max": 5.0, "seed": 3}]}))["pantographs"][0]["std"]
    modes = solvers.run_case(build_case(SMALL_LINE, "en50318-2002", 250.0, overrides={
        **COARSE_STEPS, "pantograph.head.modes": [{"frequency": 40.0, "modal_mass": 3.0, "damping_ratio": 0.02}]}))
    assert moved != base and modes["pantographs"][0]["std"] != base


# --------------------------------------------------------------------------- paths into lists
def test_paths_into_lists():
    check_path("catenary.irregularity.0.amplitude")
    check_path("pantograph.head.modes.1.frequency")
    check_path("pantograph.base_motion.0.rms")
    assert value_kind(field_info("catenary.irregularity.0.rms")) == "number"
    assert value_kind(field_info("catenary.irregularity")) == "list"
    with pytest.raises(ConfigError, match="is a list; address an item by its index"):
        check_path("catenary.irregularity.amplitude")
    with pytest.raises(ConfigError, match="unknown field 'colour'"):
        check_path("catenary.irregularity.0.colour")
    data = {"catenary": {"irregularity": [{"kind": "random", "rms": 0.001}]}}
    set_path(data, "catenary.irregularity.0.rms", 0.002)
    assert get_path(data, "catenary.irregularity.0.rms") == 0.002
    with pytest.raises(ConfigError, match="has 1 item, no item 3"):
        set_path(data, "catenary.irregularity.3.rms", 0.002)
    case = build_case("en50318-2002", "en50318-2002", 250.0, overrides={
        "pantograph.head.modes": [{"frequency": 116.0, "modal_mass": 1.0, "damping_ratio": 0.01}],
        "pantograph.head.modes.0.frequency": 339.0})
    assert get_path(case, "pantograph.head.modes.0.frequency") == 339.0


def test_a_study_parameter_by_list_path(tmp_path):
    from workbench.studies.model import SimulationModel
    from workbench.studies.spec import Study

    study = Study.model_validate({
        "schema": 1, "kind": "oat", "name": "irr", "speeds_kmh": [250],
        "model": {"catenary": "en50318-2002", "pantograph": "en50318-2002", "overrides": {
            "catenary.irregularity": [{"kind": "random", "rms": 0.001, "wavelength_min": 2.0, "wavelength_max": 50.0}]}},
        "parameters": [{"path": "catenary.irregularity.0.rms", "bounds": [0.0, 0.004]}]})
    m = SimulationModel(study, "study.yaml", tmp_path)
    assert m.nominal("catenary.irregularity.0.rms") == 0.001
    assert m.point_case({"catenary.irregularity.0.rms": 0.002}, 250)["catenary"]["irregularity"][0]["rms"] == 0.002
    with pytest.raises(ConfigError, match="no item 1"):
        m.check_path("catenary.irregularity.1.rms")


# --------------------------------------------------------------------------- errors: exit 2, one line
def _csv(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


BAD = [
    ("negative amplitude", lambda d: "catenary.irregularity=[{kind: harmonic, amplitude: -0.003, wavelength: 12.0}]",
     ["catenary.irregularity.0.amplitude", "negative"]),
    ("negative rms", lambda d: "catenary.irregularity=[{kind: random, rms: -0.001, wavelength_min: 2, wavelength_max: 50}]",
     ["catenary.irregularity.0.rms", "[0, 0.1]"]),
    ("missing field", lambda d: "catenary.irregularity=[{kind: harmonic, amplitude: 0.003}]",
     ["catenary.irregularity.0.wavelength", "required for kind harmonic"]),
    ("field of another kind", lambda d: "catenary.irregularity=[{kind: harmonic, amplitude: 0.003, wavelength: 9, rms: 1e-3}]",
     ["catenary.irregularity.0.rms", "not a field of kind harmonic"]),
    ("missing file", lambda d: f"catenary.irregularity=[{{kind: profile, file: {d}/none.csv}}]",
     ["catenary.irregularity.0.file", "none.csv", "cannot read"]),
    ("csv without the columns", lambda d: f"catenary.irregularity=[{{kind: profile, file: {_csv(d, 'ab.csv', 'a,b' + chr(10) + '0,1' + chr(10) + '5,1' + chr(10))}}}]",
     ["catenary.irregularity.0.file", "ab.csv", "columns x and dz"]),
    ("profile short of the line", lambda d: f"catenary.irregularity=[{{kind: profile, file: {_csv(d, 's.csv', 'x,dz' + chr(10) + '0,0' + chr(10) + '100,0' + chr(10))}}}]",
     ["catenary.irregularity.0.file", "s.csv", "covers x = 0 .. 100 m", "0 .. 600 m"]),
    ("history without the columns", lambda d: f"pantograph.base_motion=[{{kind: history, file: {_csv(d, 'h.csv', 'x,dz' + chr(10) + '0,0' + chr(10) + '1,0' + chr(10))}}}]",
     ["pantograph.base_motion.0.file", "h.csv", "columns t and z"]),
    ("modal masses exceed the head", lambda d: "pantograph.head.modes=[{frequency: 116, modal_mass: 9, damping_ratio: 0.01}]",
     ["pantograph.head.modes", "no positive rigid part", "7.2 kg"]),
    ("effective masses exceed the head", lambda d: "pantograph.head.modes=[{frequency: 116, modal_mass: 4, "
     "damping_ratio: 0.01, participation: 1.5}]", ["pantograph.head.modes", "effective masses", "9 kg", "7.2 kg"]),
    ("participation out of range", lambda d: "pantograph.head.modes=[{frequency: 116, modal_mass: 1, "
     "damping_ratio: 0.01, participation: 20}]", ["pantograph.head.modes.0.participation", "10"]),
    ("index into a missing list", lambda d: "catenary.irregularity.0.rms=0.001",
     ["catenary.irregularity.0.rms", "no list 'catenary.irregularity'"]),
    # inputs checked against the line (EN 50318:2002 line: 10 spans of 60 m; a run at 250 km/h lasts 8.64 s)
    ("local defect off the line", lambda d: "catenary.irregularity=[{kind: local, position: 10000, length: 2, amplitude: 0.01}]",
     ["catenary.irregularity.0.position", "10000 m is off the line", "0 .. 600 m", "10 x 60 m"]),
    ("history shorter than the run", lambda d: f"pantograph.base_motion=[{{kind: history, file: {_csv(d, 'z.csv', 't,z' + chr(10) + '0,0' + chr(10) + '1,0.001' + chr(10))}}}]",
     ["pantograph.base_motion.0.file", "z.csv", "covers t = 0 .. 1 s", "the run lasts 0 .. 8.64 s", "0 .. 600 m"]),
    ("profile dz in millimetres", lambda d: f"catenary.irregularity=[{{kind: profile, file: {_csv(d, 'mm.csv', 'x,dz' + chr(10) + '0,0' + chr(10) + '300,5' + chr(10) + '600,0' + chr(10))}}}]",
     ["catenary.irregularity.0.file", "mm.csv", "dz = 5 m at x = 300 m", "[-0.2, 0.2] m"]),
]


@pytest.mark.parametrize("label,value,fragments", BAD, ids=[b[0] for b in BAD])
def test_bad_real_line_inputs_exit_2_naming_file_and_field(tmp_path, capsys, label, value, fragments):
    assert cli.main([*SIM250, "--set", value(tmp_path)]) == 2
    assert_one_line_error(capsys.readouterr().err, fragments)


def test_a_study_names_files_relative_to_itself(tmp_path, monkeypatch):
    """A profile CSV named in a study's model.overrides (or in its inline catenary) is found beside
    the study file, whatever the working directory."""
    from studies_util import write_study
    from workbench.cli import main

    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "wire.csv").write_text("x,dz\n0,0\n5000,0.001\n")
    path = write_study(folder, {"kind": "oat", "model": {
        "catenary": "en50318-2002", "pantograph": "en50318-2002",
        "overrides": {"catenary.irregularity": [{"kind": "profile", "file": "wire.csv"}]}},
        "speeds_kmh": [250], "parameters": [{"path": "pantograph.head.mass"}]}, "rel")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert main(["run", str(path), "--dry-run", "--store", str(tmp_path / "store")]) == 0
