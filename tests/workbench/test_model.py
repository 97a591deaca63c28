import numpy as np
import pytest

from workbench.config import ConfigError, build_case, check_path, preset_names
from workbench.config.convert import pantograph_params, lift_force


def test_every_preset_combination_validates():
    for c in preset_names("catenary"):
        for p in preset_names("pantograph"):
            case = build_case(c, p, 300.0)
            assert case.catenary.name == c and case.pantograph.name == p


def test_dsa380_lift_force_reproduces_the_measured_mean_forces():
    """Seed 004: measured mean contact force 132.71 / 157.67 / 192.39 N at 250/300/350 km/h;
    the preset's law must pass through them (to the 0.01 N printed precision)."""
    case = build_case("en50318-2002", "dsa380", 300.0)
    for v, fm in ((250, 132.71), (300, 157.67), (350, 192.39)):
        assert abs(lift_force(case.pantograph, v) - fm) < 0.01


def test_dsa380_lift_force_coefficients_solve_the_papers_system():
    """The preset's a, b, c are the solution of the 3 x 3 system its comment states, built
    here from seed 004's numbers alone (section 3.2: measured means 132.71 / 157.67 /
    192.39 N at 250 / 300 / 350 km/h; static force 78.42 N, the one seed 004 found at
    250 km/h): a v^2 + b v + c = mean(v) - 78.42. Each printed coefficient must be that
    solution rounded to the digits it is printed with (half a unit in its last digit), so a
    mistyped or stale coefficient fails even where the sum at the three speeds would hide it."""
    p = build_case("en50318-2002", "dsa380", 300.0).pantograph
    assert p.lift_force.static == 78.42 and p.lift_force.applied_to == "lower_frame"
    v = np.array([250.0, 300.0, 350.0])
    a, b, c = np.linalg.solve(np.vander(v, 3), np.array([132.71, 157.67, 192.39]) - 78.42)
    aero = p.lift_force.aero
    assert abs(aero.a - a) <= 0.5e-6 and abs(aero.b - b) <= 0.5e-4 and abs(aero.c - c) <= 0.5e-2, (a, b, c)


def test_lift_force_law_is_the_published_one_at_any_speed():
    """The law static + a v^2 + b v + c with v in km/h, against a published law it was not
    fitted to: Wang, Liu et al.'s DSA380 reading (REFERENCE_CASES.md section 5), 70 N plus
    0.00095 v^2 + 0.0017 v - 0.2, at standstill and at speeds between and beyond seed 004's
    three (a law evaluated in m/s, or with a term dropped, fails by newtons), to round-off."""
    p = build_case("en50318-2002", "dsa380-wang", 300.0).pantograph
    for v in (0.0, 80.0, 160.0, 275.0, 320.0, 400.0):
        assert lift_force(p, v) == pytest.approx(70.0 + 0.00095 * v**2 + 0.0017 * v - 0.2, abs=1e-9)


def test_dsa380_study_lift_force_holds_the_measured_mean_contact_force():
    """What the uplift law is for (seed 004 section 3.2: the lifting forces are "iterated until
    the mean values of the contact force ... reached the measured values"): on the seed-004
    studies' model (studies/dsa380_optimise.yaml: its line, analysis section, element length and
    refitted a, b, c; FE instead of the modal solver, whose mean is within 0.01 % of FE there)
    the nominal DSA380's mean contact force is within EN 50318:2018's +-2.5 N of the measured
    means, the tolerance seed 004 accepts its own model by (section 3.2). The preset's law alone
    is not: it puts the measured means into the uplift, and the lower-frame spring then takes
    k1 x rise off the contact force (3-6 N here, docs/FINDINGS.md), which this also checks."""
    import yaml
    from pathlib import Path

    from workbench.engine import solvers

    study = yaml.safe_load((Path(__file__).parents[2] / "studies" / "dsa380_optimise.yaml").read_text())
    over = dict(study["model"]["overrides"])
    over["analysis.spans"] = study["analysis"]["spans"]
    over["solver.element_length"] = study["solver"]["element_length"]
    over["solver.stop_after_window"] = study["solver"]["stop_after_window"]
    preset_law = {k: v for k, v in over.items() if not k.startswith("pantograph.lift_force.aero")}
    for v, fm in ((250, 132.71), (300, 157.67), (350, 192.39)):
        res = solvers.solve(build_case(study["model"]["catenary"], study["model"]["pantograph"], float(v), overrides=over))
        assert abs(res.stats[0]["mean"] - fm) <= 2.5, (v, res.stats[0]["mean"])
        res = solvers.solve(build_case(study["model"]["catenary"], study["model"]["pantograph"], float(v),
                                   overrides=preset_law))
        assert res.stats[0]["mean"] < fm - 2.5, (v, res.stats[0]["mean"])


def test_stage_order_and_names():
    case = build_case("en50318-2002", "cx", 300.0)
    pp = pantograph_params(case.pantograph, 300.0)
    assert pp.masses == (8.5, 4.63, 4.8) and pp.stiffness[-1] == 1.0
    two = pantograph_params(build_case("en50318-2002", "en50318-2002", 300.0).pantograph, 300.0)
    assert two.masses == (7.2, 15.0)


def test_override_sets_any_field():
    case = build_case("en50318-2002", "en50318-2002", 250.0,
                      overrides={"pantograph.head.mass": 7.0, "catenary.contact_wire.tension": 22000})
    assert case.pantograph.head.mass == 7.0 and case.catenary.contact_wire.tension == 22000


@pytest.mark.parametrize("overrides, fragment", [
    ({"pantograph.head.mas": 1.0}, "unknown field 'mas'; allowed here: mass, stiffness, damping"),
    ({"pantograph.head.mass": -1.0}, "pantograph.head.mass: Input should be greater than 0; allowed range (0, 500]"),
    ({"catenary.contact_wire.tension": "high"}, "catenary.contact_wire.tension: Input should be a valid number"),
    ({"analysis.spans": [6, 4]}, "analysis.spans: need 0 <= first < last <= 10"),
])
def test_bad_values_name_the_field_and_range(overrides, fragment):
    with pytest.raises(ConfigError) as exc:
        build_case("en50318-2002", "en50318-2002", 250.0, overrides=overrides)
    assert fragment in str(exc.value)


def test_bad_file_names_file_and_field(tmp_path):
    f = tmp_path / "panto.yaml"
    f.write_text("head: {mass: 7, stiffness: 4000, damping: 10, colour: red}\nuplift: {static: 100}\n")
    with pytest.raises(ConfigError) as exc:
        build_case("en50318-2002", str(f), 250.0)
    msg = str(exc.value)
    assert str(f) in msg and "pantograph.head.colour: unknown field" in msg


def test_missing_preset_is_reported():
    with pytest.raises(ConfigError, match="neither a preset"):
        build_case("no-such-line", "cx", 250.0)


def test_check_path():
    check_path("catenary.droppers.stiffness")
    with pytest.raises(ConfigError, match="is a value, not a section"):
        check_path("pantograph.head.mass.kg")


def test_mapping_override_is_not_mutated_by_later_paths():
    """A section given as a mapping, refined by dotted paths, must not change the caller's
    mapping (a study reuses it for every design point)."""
    section = {"mass": 1.0, "stiffness": 0.0}
    overrides = {"catenary.steady_arm": section, "catenary.steady_arm.mass": 2.0}
    a = build_case("en50318-2002", "en50318-2002", 250.0, overrides=overrides)
    assert a.catenary.steady_arm.mass == 2.0 and section == {"mass": 1.0, "stiffness": 0.0}
    b = build_case("en50318-2002", "en50318-2002", 250.0, overrides={"catenary.steady_arm": section})
    assert b.catenary.steady_arm.mass == 1.0


def test_the_old_name_uplift_reads_as_lift_force_and_keys_the_same_runs(tmp_path):
    """``pantograph.uplift`` (the lift force's name before 2026-12-21) still reads: as a YAML
    section, as an override path and as a study parameter path, and the case it gives has the
    run key of the case written with today's name (the key hashes the first name)."""
    from workbench.engine.store import run_key
    from workbench.studies.spec import Parameter

    new = build_case("en50318-2002", "en50318-2002", 250.0, overrides={"pantograph.lift_force.static": 110.0})
    old = build_case("en50318-2002", "en50318-2002", 250.0, overrides={"pantograph.uplift.static": 110.0})
    assert old.pantograph.lift_force.static == new.pantograph.lift_force.static == 110.0
    a, b = old.model_dump(mode="json"), new.model_dump(mode="json")
    assert a == b and "lift_force" in a["pantograph"] and "uplift" not in a["pantograph"]
    legacy = {**a, "pantograph": {("uplift" if k == "lift_force" else k): v for k, v in a["pantograph"].items()}}
    assert run_key(a, "v") == run_key(legacy, "v")          # a record stored before the rename is a hit
    pan = tmp_path / "p.yaml"
    pan.write_text("head: {mass: 7, stiffness: 4000, damping: 10}\nuplift: {static: 100, applied_to: head}\n")
    assert build_case("en50318-2002", str(pan), 250.0).pantograph.lift_force.static == 100.0
    pan.write_text("head: {mass: 7, stiffness: 4000, damping: 10}\nuplift: {static: 100}\nlift_force: {static: 90}\n")
    with pytest.raises(ConfigError, match="lift_force only"):
        build_case("en50318-2002", str(pan), 250.0)
    assert Parameter(path="pantograph.uplift.static").path == "pantograph.lift_force.static"
    check_path("pantograph.uplift.aero.a")
