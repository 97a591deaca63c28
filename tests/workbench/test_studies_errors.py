"""Bad study files: one clear message naming the file and the field, exit status 2, no traceback."""
from __future__ import annotations

import subprocess
import sys

import pytest

from studies_util import assert_one_line_error, write_study
from workbench import cli

SIM = {"kind": "oat", "model": {"catenary": "en50318-2002", "pantograph": "en50318-2002"},
       "speeds_kmh": [250], "parameters": [{"path": "pantograph.head.mass"}]}
OPT = {**SIM, "kind": "optimise", "parameters": [{"path": "pantograph.head.mass", "bounds": [5, 10]}]}
FUN = {"kind": "sobol", "model": {"function": "ishigami"}, "parameters": [{"path": "x1"}, {"path": "x2"}]}

CASES = [
    ("unknown kind", {**SIM, "kind": "sobbol"}, ["kind", "unknown kind 'sobbol'", "oat, local, morris"]),
    ("unknown parameter path", {**SIM, "parameters": [{"path": "pantograph.head.mas"}]},
     ["parameters.0.path", "unknown field 'mas'", "mass, stiffness, damping"]),
    ("unknown section", {**SIM, "parameters": [{"path": "pantograf.head.mass"}]},
     ["parameters.0.path", "unknown field 'pantograf'"]),
    ("function input", {**FUN, "parameters": [{"path": "x9"}]}, ["parameters.0.path", "not an input", "x1, x2, x3"]),
    ("bounds reversed", {**SIM, "parameters": [{"path": "pantograph.head.mass", "bounds": [10, 5]}]},
     ["parameters.0", "bounds [10.0, 5.0] reversed"]),
    ("bounds outside schema", {**SIM, "parameters": [{"path": "pantograph.head.mass", "bounds": [-1, 10]}]},
     ["parameters.0.bounds", "pantograph.head.mass", "allowed range (0, 500]"]),
    ("n not a power of two", {**FUN, "options": {"n": 1000}}, ["options.n", "not a power of two", "use 512 or 1024"]),
    ("segments", {**FUN, "kind": "optimise", "parameters": [{"path": "x1", "segments": 10}]},
     ["parameters.0", "segments 10", "2^bits - 1"]),
    ("missing preset", {**SIM, "model": {"catenary": "en50318-2002", "pantograph": "dsa999"}},
     ["model.pantograph", "'dsa999'", "neither a preset", "dsa380"]),
    ("missing file", {**SIM, "model": {"catenary": "my_line.yaml", "pantograph": "cx"}},
     ["model.catenary", "my_line.yaml: no such file"]),
    ("wrong type: speeds", {**SIM, "speeds_kmh": "fast"}, ["speeds_kmh", "valid list"]),
    ("wrong type: option", {**FUN, "kind": "morris", "options": {"trajectories": "many"}},
     ["options.trajectories", "valid integer"]),
    ("unknown option", {**FUN, "options": {"N": 64}}, ["options.N", "unknown field"]),
    ("typo in a top-level field", {**SIM, "paramters": []}, ["paramters", "unknown field"]),
    ("speed out of range", {**SIM, "speeds_kmh": [900]}, ["speeds_kmh", "900"]),
    ("objective output", {**SIM, "objective": {"output": "sigma"}}, ["objective.output", "'sigma'", "std"]),
    ("bounds needed", {**SIM, "kind": "morris"}, ["parameters.0.bounds", "required by kind 'morris'"]),
    ("constraint on a function", {**FUN, "kind": "optimise", "options": {"constraints": {"en50367": True}}},
     ["options.constraints.en50367", "needs a simulation"]),
    ("trailing of one", {**SIM, "objective": {"pantograph": 2}}, ["objective.pantograph", "outside 0..0"]),
    # parameters must be real-valued fields the model has
    ("list-valued parameter", {**SIM, "parameters": [{"path": "catenary.droppers.positions"}]},
     ["parameters.0.path", "'catenary.droppers.positions' is a list", "real-valued"]),
    ("section as parameter", {**SIM, "parameters": [{"path": "catenary.droppers", "bounds": [1, 2]}]},
     ["parameters.0.path", "'catenary.droppers' is a section"]),
    ("text parameter", {**SIM, "parameters": [{"path": "catenary.name"}]}, ["parameters.0.path", "is a text field"]),
    ("true/false parameter", {**SIM, "parameters": [{"path": "solver.static_correction"}]},
     ["parameters.0.path", "is a true/false field"]),
    ("choice parameter", {**SIM, "parameters": [{"path": "contact.law"}]},
     ["parameters.0.path", "is one of 'penalty', 'hunt_crossley'"]),
    ("integer parameter", {**SIM, "kind": "morris", "parameters": [{"path": "catenary.spans.count", "bounds": [4, 8]}]},
     ["parameters.0.path", "'catenary.spans.count' is an integer field"]),
    ("stage a 2-mass pantograph lacks", {**SIM, "parameters": [{"path": "pantograph.upper_frame.mass"}]},
     ["parameters.0.path", "no pantograph.upper_frame", "en50318-2002", "head, lower_frame"]),
    ("missing stage with bounds", {**SIM, "kind": "morris",
                                   "parameters": [{"path": "pantograph.upper_frame.mass", "bounds": [1, 5]}]},
     ["parameters.0.path", "no pantograph.upper_frame"]),
    ("wire of a rigid catenary", {**SIM, "model": {"catenary": "metro-rigid", "pantograph": "metro-3mass"},
                                  "speeds_kmh": [80], "parameters": [{"path": "catenary.contact_wire.tension"}]},
     ["parameters.0.path", "no catenary.contact_wire", "metro-rigid"]),
    ("second parameter bad", {**SIM, "parameters": [{"path": "pantograph.head.mass"}, {"path": "catenary.droppers"}]},
     ["parameters.1.path", "is a section"]),
    ("non-numeric calibration path", {**SIM, "calibration": {"path": "pantograph.lift_force.applied_to", "target_mean": 100}},
     ["calibration.path", "is one of 'head'"]),
    ("calibration target nan", {**SIM, "calibration": {"target_mean": float("nan")}},
     ["calibration.target_mean", "nan is not a mean contact force", "(0, 1000]"]),
    ("nominal inf", {**SIM, "parameters": [{"path": "pantograph.head.mass", "nominal": float("inf")}]},
     ["parameters.0.nominal", "inf is not finite"]),
    ("parameter path not text", {**SIM, "parameters": [{"path": 3}]}, ["parameters.0.path", "valid string"]),
    ("parameter entry null", {**SIM, "parameters": [None]},
     ["parameters.0: expected the form `parameters: [{path: pantograph.head.mass}"]),
    ("parameters not a list", {**SIM, "parameters": "pantograph.head.mass"},
     ["parameters: 'pantograph.head.mass' is not the expected form", "parameters: [{path: pantograph.head.mass}"]),
    # test-function options are typed
    ("linear coefficients text", {**FUN, "kind": "oat", "model": {"function": "linear", "options": {"coefficients": "abc"}},
                                  "parameters": [{"path": "x1"}]},
     ["model.options.coefficients", "valid dictionary"]),
    ("linear coefficient text", {**FUN, "kind": "oat", "model": {"function": "linear",
                                                                 "options": {"coefficients": {"x1": "abc"}}},
                                 "parameters": [{"path": "x1"}]},
     ["model.options.coefficients.x1", "valid number"]),
    ("linear coefficients list", {**FUN, "kind": "oat", "model": {"function": "linear", "options": {"coefficients": [1, 2]}},
                                  "parameters": [{"path": "x1"}]},
     ["model.options.coefficients", "valid dictionary"]),
    ("unknown function option", {**FUN, "model": {"function": "ishigami", "options": {"c": 1}}},
     ["model.options.c", "unknown field", "allowed here: sleep_s, fail_above, a, b"]),
    ("ishigami a list", {**FUN, "model": {"function": "ishigami", "options": {"a": [7]}}},
     ["model.options.a", "valid number"]),
    ("sleep_s negative", {**FUN, "model": {"function": "ishigami", "options": {"sleep_s": -1}}},
     ["model.options.sleep_s", "allowed range [0, 3600]"]),
    ("quadratic weight of no input", {**FUN, "kind": "optimise", "model": {"function": "quadratic",
                                                                           "options": {"weights": {"x9": 2}}},
                                      "parameters": [{"path": "x1"}]},
     ["model.options.weights.x9", "not an input", "x1, x2"]),
    ("rastrigin amplitude text", {**FUN, "kind": "optimise", "model": {"function": "rastrigin",
                                                                       "options": {"amplitude": "big"}},
                                  "parameters": [{"path": "x1"}]},
     ["model.options.amplitude", "valid number"]),
    ("function name not text", {**FUN, "model": {"function": ["ishigami"]}}, ["model.function", "valid string"]),
    # the model: inline components, overrides and sections
    ("inline catenary out of range", {**SIM, "model": {"catenary": {"spans": {"count": 1, "length": 60}},
                                                       "pantograph": "cx"}},
     ["model.catenary.spans.count", "allowed range [2, 200]"]),
    ("inline pantograph wrong shape", {**SIM, "model": {"catenary": "en50318-2002", "pantograph": {"head": 3}}},
     ["model.pantograph.head", "valid dictionary"]),
    ("catenary a number", {**SIM, "model": {"catenary": 3, "pantograph": "cx"}},
     ["model.catenary: Input should be a valid string"]),
    ("analysis window past the line", {**SIM, "analysis": {"spans": [0, 99]}},
     [": analysis.spans: need 0 <= first < last <= 10, got (0, 99)"]),
    ("model not a mapping", {**SIM, "model": "en50318-2002"},
     ["model: 'en50318-2002' is not the expected form", "write `model: {catenary: en50318-2002, pantograph:"]),
    ("overrides not a mapping", {**SIM, "model": {**SIM["model"], "overrides": [1, 2]}},
     ["model.overrides", "valid dictionary"]),
    ("override of the wrong shape", {**SIM, "model": {**SIM["model"], "overrides": {"catenary.droppers.positions": {"a": 1}}}},
     ["model.overrides", "catenary.droppers.positions", "valid list"]),
    ("override value not a number", {**SIM, "model": {**SIM["model"], "overrides": {"pantograph.head.mass": "heavy"}}},
     ["model.overrides", "pantograph.head.mass", "valid number", "(0, 500]"]),
    ("override into a value", {**SIM, "model": {**SIM["model"], "overrides": {"pantograph.head": 3,
                                                                            "pantograph.head.mass": 3}}},
     ["model.overrides", "'head' is a value, not a section"]),
    ("override of an unknown path", {**SIM, "model": {**SIM["model"], "overrides": {"catenary.spans.cnt": 4}}},
     ["model.overrides", "unknown field 'cnt'", "count, length"]),
    ("solver time step nan", {**SIM, "solver": {"time_step": float("nan")}},
     ["solver.time_step", "nan is not a finite number", "(1e-06, 0.01]"]),
    ("contact law unknown", {**SIM, "contact": {"law": "hertz"}}, ["contact.law", "'penalty' or 'hunt_crossley'"]),
    ("speed nan", {**SIM, "speeds_kmh": [float("nan")]}, ["speeds_kmh", "nan outside (0, 600]"]),
    ("pantographs count 0", {**SIM, "pantographs": {"count": 0}}, ["pantographs.count", "allowed range [1, 4]"]),
    ("execution jobs 0", {**FUN, "execution": {"jobs": 0}}, ["execution.jobs", "allowed range [1, 1024]"]),
    ("schema 2", {**FUN, "schema": 2}, ["schema: 2", "schema 1, the only version there is", "write `schema: 1`"]),
    ("scenarios an empty list", {**FUN, "kind": "optimise", "scenarios": []},
     ["scenarios", "an empty list", "leave 'scenarios' out for none"]),
    ("parameter its component lacks", {**SIM, "model": {**SIM["model"], "overrides": {"catenary.irregularity": [
        {"kind": "harmonic", "amplitude": 0.001, "wavelength": 10.0}]}},
        "parameters": [{"path": "catenary.irregularity.0.rms"}]},
     ["parameters.0.path", "'catenary.irregularity.0.rms'", "kind harmonic, which has no rms",
      "its fields: amplitude, wavelength, phase"]),
    ("optional field left unset", {**SIM, "model": {**SIM["model"], "overrides": {"catenary.irregularity": [
        {"kind": "harmonic", "amplitude": 0.001, "wavelength": 10.0}]}},
        "parameters": [{"path": "catenary.irregularity.0.phase"}]},
     ["parameters.0.path", "'catenary.irregularity.0.phase'", "leaves it unset"]),
    ("name a path", {**FUN, "name": "../elsewhere"}, ["name", "plain folder name"]),
    ("key not text", {**FUN, 1: 2}, ["Keys should be strings"]),
    # design constraints of a pantograph one can build (workbench/studies/buildable.py)
    ("static range empty", {**OPT, "options": {"constraints": {"static_characteristic": {
        "working_range": [0.2, -0.2], "tolerance_pct": 10}}}},
     ["options.constraints.static_characteristic.working_range", "[0.2, -0.2]", "h_min < h_max"]),
    ("static band below zero", {**OPT, "options": {"constraints": {"static_characteristic": {
        "working_range": [-0.2, 0.2], "band": [-10, 80]}}}},
     ["options.constraints.static_characteristic.band", "[-10.0, 80.0]", "0 <= F_min < F_max"]),
    ("static band and tolerance", {**OPT, "options": {"constraints": {"static_characteristic": {
        "working_range": [-0.2, 0.2], "band": [60, 80], "tolerance_pct": 10}}}},
     ["options.constraints.static_characteristic", "band", "tolerance_pct", "one of them"]),
    ("static characteristic of a function", {**FUN, "kind": "optimise", "options": {"constraints": {
        "static_characteristic": {"working_range": [-0.2, 0.2], "tolerance_pct": 10}}}},
     ["options.constraints.static_characteristic", "needs a simulation"]),
    ("min damping negative", {**OPT, "options": {"constraints": {"min_damping": {"pantograph.head.damping": -1}}}},
     ["options.constraints.min_damping", "pantograph.head.damping: -1 N s/m outside [0, 1e5]"]),
    ("min damping unknown stage", {**OPT, "options": {"constraints": {"min_damping": {
        "pantograph.upper_frame.damping": 5}}}},
     ["options.constraints.min_damping.pantograph.upper_frame.damping", "not a stage damping", "head, lower_frame"]),
    ("min damping not a damping", {**OPT, "options": {"constraints": {"min_damping": {"pantograph.head.mass": 5}}}},
     ["options.constraints.min_damping.pantograph.head.mass", "pantograph.<stage>.damping"]),
    # surrogates (docs/SURROGATES.md)
    ("surrogate runs too few", {**FUN, "options": {"surrogate": {"runs": 5}}},
     ["options.surrogate.runs", "5 runs are too few", "2 parameters", "at least 12"]),
    ("surrogate runs not an integer", {**FUN, "options": {"surrogate": {"runs": 100.5}}},
     ["options.surrogate.runs", "valid integer"]),
    ("surrogate runs missing", {**FUN, "options": {"surrogate": {}}}, ["options.surrogate.runs", "Field required"]),
    ("surrogate method unknown", {**FUN, "options": {"surrogate": {"runs": 64, "method": "kriging"}}},
     ["options.surrogate.method", "'pce'"]),
    ("surrogate initial above runs", {**FUN, "options": {"surrogate": {"runs": 64, "initial": 128}}},
     ["options.surrogate", "initial: 128 exceeds runs = 64"]),
    ("surrogate with n", {**FUN, "options": {"n": 64, "surrogate": {"runs": 64}}},
     ["options", "n: not used with surrogate"]),
    ("surrogate convergence", {**FUN, "options": {"surrogate": {"runs": 64}, "convergence": [8, 64]}},
     ["options.convergence", "8 must lie in [12, runs = 64]"]),
    ("optimise surrogate runs too few", {**FUN, "kind": "optimise", "options": {"surrogate": {"runs": 4}}},
     ["options.surrogate.runs", "4 are too few", "at least 6"]),
    ("optimise surrogate method", {**FUN, "kind": "optimise", "options": {"surrogate": {"runs": 40, "method": "pce"}}},
     ["options.surrogate.method", "'gp'"]),
    ("optimise surrogate initial", {**FUN, "kind": "optimise", "options": {"surrogate": {"runs": 40, "initial": 2}}},
     ["options.surrogate.initial", "at least k + 1 = 3"]),
    ("pareto surrogate runs too few", {**FUN, "kind": "pareto", "model": {"function": "zdt1"},
                                       "objectives": [{"output": "f1"}, {"output": "f2"}],
                                       "options": {"surrogate": {"runs": 5}}},
     ["options.surrogate.runs", "5 are too few", "at least 6"]),
    ("several errors, one line", {**FUN, "kind": "morris", "options": {"trajectories": 0, "levels": -1}},
     ["options.trajectories", "[2, 10000]", "and 1 more: options.levels"]),
    # the common shapes written another way: the expected YAML form, not pydantic's wording
    ("objective as a word", {**SIM, "objective": "std"},
     ["objective: 'std' is not the expected form", "write `objective: {output: std}`"]),
    ("parameters as paths", {**SIM, "parameters": ["pantograph.head.mass"]},
     ["parameters.0: 'pantograph.head.mass' is not the expected form", "parameters: [{path: pantograph.head.mass}"]),
    ("scenarios as names", {**OPT, "scenarios": ["benchmark-2015-like"]},
     ["scenarios.0: 'benchmark-2015-like'", "scenarios: [{name: other-line, catenary: benchmark-2015-like}"]),
    ("a path listed twice", {**SIM, "parameters": [{"path": "pantograph.head.mass"}, {"path": "pantograph.head.mass"}]},
     ["'pantograph.head.mass' is listed twice (parameters.0 and parameters.1)"]),
    # a nominal outside the bounds: given, or the model's own value
    ("nominal outside bounds", {**OPT, "parameters": [{"path": "pantograph.head.mass", "nominal": 20, "bounds": [5, 10]}]},
     ["parameters.0.nominal", "20 lies outside bounds [5, 10]"]),
    ("model value outside bounds", {**OPT, "parameters": [{"path": "pantograph.head.mass", "bounds": [20, 30]}]},
     ["parameters.0 (pantograph.head.mass)", "the model's value 7.2 lies outside bounds [20, 30]",
      "give parameters.nominal inside them"]),
]


@pytest.mark.parametrize("label,study,fragments", CASES, ids=[c[0] for c in CASES])
def test_bad_study_gives_one_clear_message(tmp_path, capsys, label, study, fragments):
    path = write_study(tmp_path, study, "bad")
    assert cli.main(["run", str(path), "--store", str(tmp_path / "store"), "--dry-run"]) == 2
    assert_one_line_error(capsys.readouterr().err, fragments, starts=f"error: {path}: ")   # names the file first


def _deep(n: int) -> bytes:
    return ("schema: 1\nkind: oat\nmodel: " + "[" * n + "]" * n + "\n").encode()


def _alias_bomb() -> bytes:
    lines = ["schema: 1", "kind: oat", "a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]
    return ("\n".join(lines) + "\n").encode()


RAW = [
    ("binary", b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", ["a binary file, not a YAML study file"]),
    ("latin-1", "schema: 1\nkind: oat\nname: caténaire\n".encode("latin-1"),
     ["not UTF-8 text (byte 0xe9 at offset 29)", "save the study file as UTF-8"]),
    ("utf-16", "schema: 1\nkind: oat\n".encode("utf-16"), ["a binary file"]),
    ("deep nesting", _deep(5000), ["nested too deeply"]),
    ("nesting past the limit", _deep(40), ["nested deeper than 32 levels"]),
    ("alias bomb", _alias_bomb(), ["more than 200000 values"]),
    ("a list", b"- schema: 1\n- kind: oat\n", ["a study file is a mapping"]),
    ("a scalar", b"just words\n", ["a study file is a mapping"]),
    ("empty", b"", ["a study file is a mapping"]),
    ("bad YAML", b"schema: 1\nkind: [oat\n", ["not valid YAML", "line 3"]),
    ("tab indentation", b"schema: 1\nmodel:\n\tfunction: ishigami\n", ["not valid YAML"]),
]


@pytest.mark.parametrize("label,raw,fragments", RAW, ids=[c[0] for c in RAW])
def test_unreadable_study_file_gives_one_clear_message(tmp_path, capsys, label, raw, fragments):
    path = tmp_path / "bad.yaml"
    path.write_bytes(raw)
    assert cli.main(["run", str(path), "--store", str(tmp_path / "store"), "--dry-run"]) == 2
    assert_one_line_error(capsys.readouterr().err, fragments, starts=f"error: {path}: ")


def test_nan_coefficient_is_legal_input(tmp_path, capsys):
    """A .nan coefficient is accepted by the option check (its runs have NaN outputs: the
    execution layer's business, not the loader's)."""
    path = write_study(tmp_path, {"kind": "oat", "model": {"function": "linear",
                                                           "options": {"coefficients": {"x1": float("nan")}}},
                                  "parameters": [{"path": "x1"}]}, "nan")
    assert cli.main(["run", str(path), "--store", str(tmp_path / "store"), "--dry-run"]) == 0
    assert "3 runs planned" in capsys.readouterr().out


def test_missing_schema_and_bad_yaml(tmp_path, capsys):
    p = tmp_path / "noschema.yaml"
    p.write_text("kind: oat\n")
    assert cli.main(["run", str(p)]) == 2
    assert "schema: missing" in capsys.readouterr().err
    p.write_text("schema: 1\nkind: [oat\n")
    assert cli.main(["run", str(p)]) == 2
    assert "not valid YAML" in capsys.readouterr().err


def test_bad_study_in_a_subprocess_has_no_traceback(tmp_path):
    path = write_study(tmp_path, {**FUN, "options": {"n": 100}}, "bad")
    proc = subprocess.run([sys.executable, "-m", "workbench", "run", str(path)], capture_output=True, text=True,
                          cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.startswith(f"error: {path}: options.n: n = 100 is not a power of two")
    assert "Traceback" not in proc.stderr and not (tmp_path / "results").exists()


@pytest.mark.parametrize("label,raw,fragment", [
    ("binary", b"\xff\xfe\x00\x01", "a binary file"),
    ("deep nesting", _deep(5000), "nested too deeply"),
    ("list parameter", None, "'catenary.droppers.positions' is a list"),
])
def test_hostile_study_in_a_subprocess_has_no_traceback(tmp_path, label, raw, fragment):
    if raw is None:
        path = write_study(tmp_path, {**SIM, "parameters": [{"path": "catenary.droppers.positions"}]}, "bad")
    else:
        path = tmp_path / "bad.yaml"
        path.write_bytes(raw)
    proc = subprocess.run([sys.executable, "-m", "workbench", "run", str(path), "--dry-run"],
                          capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert_one_line_error(proc.stderr, [fragment], starts=f"error: {path}: ")


# --------------------------------------------------------------------------- the wrong kind of file
def _preset(kind: str, name: str):
    from importlib import resources

    return str(resources.files("workbench") / "presets" / kind / f"{name}.yaml")


def test_preset_file_given_to_run_says_what_it_is(capsys):
    path = _preset("pantograph", "cx")
    assert cli.main(["run", path, "--dry-run"]) == 2
    assert_one_line_error(capsys.readouterr().err, [f"{path} is a pantograph file, not a study file",
                                                    f"`--pantograph {path}`"])
    path = _preset("catenary", "metro-rigid")
    assert cli.main(["run", path, "--dry-run"]) == 2
    assert_one_line_error(capsys.readouterr().err, [f"{path} is a catenary file, not a study file"])


def test_results_folder_and_store_given_to_run(tmp_path, capsys):
    folder = tmp_path / "results" / "q"
    folder.mkdir(parents=True)
    (folder / "summary.json").write_text('{"study": "q", "kind": "oat", "provenance": {}}')
    for given in (folder, folder / "summary.json"):
        assert cli.main(["run", str(given)]) == 2
        assert_one_line_error(capsys.readouterr().err, [f"{folder} is a study's results folder, not a study file",
                                                        f"`python -m workbench report {folder}`"])
    store = tmp_path / "store"
    (store / "runs").mkdir(parents=True)
    assert cli.main(["run", str(store)]) == 2
    assert_one_line_error(capsys.readouterr().err, [f"{store} is a run store", f"store info --store {store}"])
