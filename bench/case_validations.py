"""``python -m bench.case_validations``: how often a study validates a whole ``Case`` and reads
(and hashes) a profile file, for one small OAT study (2 parameters x 2 steps at 2 speeds: 10
runs, FE, coarse steps, on a catenary with a measured-profile irregularity, an empty store, in
this process). Each distinct case is built and validated once on its way to the solver
(docs/EXTENDING.md, "The house"); the counts show it."""
from __future__ import annotations

import builtins
import tempfile
from pathlib import Path

import numpy as np


def count() -> dict:
    import workbench
    from workbench.config import schema

    tmp = Path(tempfile.mkdtemp())
    wire = tmp / "wire.csv"
    x = np.linspace(0.0, 600.0, 400)
    wire.write_text("x,dz\n" + "".join(f"{a},{0.003 * np.sin(a / 7)}\n" for a in x))
    study = {"schema": 1, "name": "count", "kind": "oat", "speeds_kmh": [150, 200],
             "model": {"catenary": "en50318-2002", "pantograph": "en50318-2002",
                       "overrides": {"catenary.irregularity": [{"kind": "profile", "file": str(wire)}]}},
             "solver": {"kind": "fe", "time_step": 2e-3, "element_length": 1.0},
             "parameters": [{"path": "pantograph.head.mass"}, {"path": "pantograph.head.stiffness"}],
             "options": {"steps": [-0.1, 0.1]}}
    counts = {"case_validations": 0, "profile_reads": 0}
    validate = schema.Case.model_validate.__func__
    real_open = builtins.open

    def counted_validate(cls, *a, **k):
        if cls is schema.Case:
            counts["case_validations"] += 1
        return validate(cls, *a, **k)

    def counted_open(f, *a, **k):
        if str(f) == str(wire):
            counts["profile_reads"] += 1
        return real_open(f, *a, **k)

    schema.Case.model_validate = classmethod(counted_validate)
    builtins.open = counted_open
    try:
        s = workbench.run_study(study, store=tmp / "store", results=tmp / "results")
    finally:
        schema.Case.model_validate = classmethod(validate)
        builtins.open = real_open
    return {"runs": s.summary["provenance"]["runs"], **counts}


if __name__ == "__main__":
    print(count())
