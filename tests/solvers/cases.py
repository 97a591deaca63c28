"""Small models shared by the tests: plain dataclasses for the solver tests, and ``SMALL_LINE``, the
same small line as a catenary mapping (as a YAML file holds it) for the workbench tests."""
import dataclasses

from solvers.params import CatenaryParams, PantographParams, StitchParams, WireParams

EN50318 = CatenaryParams(
    n_spans=10, span_length=60.0, encumbrance=1.2,
    contact=WireParams(20000.0, 1.35, 195.0), messenger=WireParams(16000.0, 1.07, 131.7),
    dropper_positions=(5.0, 10.5, 17.0, 23.5, 30.0, 36.5, 43.0, 49.5, 55.0))

SMALL = CatenaryParams(
    n_spans=3, span_length=30.0, encumbrance=1.2,
    contact=WireParams(20000.0, 1.35, 195.0), messenger=WireParams(16000.0, 1.07, 131.7),
    dropper_positions=(3.0, 9.0, 15.0, 21.0, 27.0))

# SMALL as the workbench reads a catenary (the numerics fingerprint's line), and the coarse steps
# that keep a run of it well under a second
SMALL_LINE = {"name": "three-span", "spans": {"count": 3, "length": 30.0}, "encumbrance": 1.2,
              "contact_wire": {"tension": 20000.0, "linear_mass": 1.35, "bending_stiffness": 195.0},
              "messenger_wire": {"tension": 16000.0, "linear_mass": 1.07, "bending_stiffness": 131.7},
              "droppers": {"positions": [3.0, 9.0, 15.0, 21.0, 27.0]}}
COARSE_STEPS = {"solver.time_step": 2e-3, "solver.element_length": 1.0}

PANTO2 = PantographParams(masses=(7.2, 15.0), stiffness=(4200.0, 50.0), damping=(10.0, 90.0), lift_force=120.0)

STITCHED = dataclasses.replace(SMALL, n_spans=4, stitch=StitchParams(WireParams(3500.0, 0.31, 10.0), 12.0))
