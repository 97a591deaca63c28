"""Discoverability: presets, params, --version, help on every option (issue 12 item 2)."""
from __future__ import annotations

import argparse
import json

import pytest

from workbench.cli import build_parser, main
from workbench.config.load import preset_names


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("pantograph-workbench ") and "numerics " in out


def test_presets_list_every_preset_with_source_and_uncertain_values(capsys):
    assert main(["presets", "--json"]) == 0
    items = json.loads(capsys.readouterr().out)
    assert {(p["kind"], p["name"]) for p in items} == {(k, n) for k in ("catenary", "pantograph")
                                                         for n in preset_names(k)}
    assert all(p["source"] for p in items)
    en = next(p for p in items if p["kind"] == "catenary" and p["name"] == "en50318-2002")
    assert any(u.startswith("droppers.linear_mass:") for u in en["uncertain"])   # the file's own mark
    assert main(["presets"]) == 0
    assert "datong-xian-like: Stitched catenary" in capsys.readouterr().out


def test_params_show_unit_range_value_and_whether_a_study_may_vary_it(capsys):
    assert main(["params", "--pantograph", "cx", "--json"]) == 0
    rows = {r["path"]: r for r in json.loads(capsys.readouterr().out)}
    head = rows["pantograph.head.mass"]
    assert head["unit"] == "kg" and head["range"] == "(0, 500]" and head["value"] == 8.5 and head["variable"]
    assert not rows["pantograph.lift_force.applied_to"]["variable"]          # a choice is set, not studied
    assert "pantograph.upper_frame.mass" in rows                         # cx has three stages
    assert not any(p.startswith("catenary.") for p in rows)              # only what was asked for
    assert main(["params", "--pantograph", "en50318-2002", "--json"]) == 0
    two = {r["path"] for r in json.loads(capsys.readouterr().out)}
    assert "pantograph.upper_frame.mass" not in two and "pantograph.lower_frame.mass" in two
    assert main(["params", "--section", "operation"]) == 0
    out = capsys.readouterr().out
    assert "operation.speed_kmh" in out and "km/h" in out and "(0, 600]" in out


def test_every_option_of_every_command_has_help():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    missing = [f"{name} {act.option_strings or act.dest}" for name, sp in sub.choices.items()
               for act in sp._actions if not isinstance(act, argparse._HelpAction) and not act.help]
    assert missing == []
