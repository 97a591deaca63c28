"""Every shipped example study validates and plans (dry run: nothing is simulated)."""
from __future__ import annotations

from pathlib import Path

import pytest

from workbench import cli
from workbench.study_kinds import names

EXAMPLES = sorted((Path(__file__).parents[2] / "studies" / "examples").glob("*.yaml"))


def test_an_example_for_every_kind():
    import yaml

    assert {yaml.safe_load(p.read_text())["kind"] for p in EXAMPLES} == set(names())


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_dry_run(tmp_path, capsys, path):
    assert cli.main(["run", str(path), "--dry-run", "--store", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "runs planned" in out or "GA phase" in out
