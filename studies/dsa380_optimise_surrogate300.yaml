# studies/dsa380_optimise.yaml at 300 km/h with the GA replaced by a GP expected-improvement
# search (docs/SURROGATES.md): the same model, grid, constraints and descent.  320 designs
# (+ nominal + descent, ~16 runs per descent move) against the GA's 100 x 20 = 2000 (+ descent):
# under a fifth.  Compare targets.300.optimum.objective with dsa380_optimise's 300 km/h optimum
# (the issue-24 criterion: within 1 %).  Model notes: see studies/dsa380_optimise.yaml.
schema: 1
name: dsa380_optimise_surrogate300
kind: optimise
description: DSA380 eight-parameter GP expected-improvement search + descent at 300 km/h (seed 004 model)
model:
  catenary: datong-xian-like
  pantograph: dsa380
  overrides:
    catenary.spans.count: 14
    pantograph.lift_force.aero.a: 0.002084    # refitted lift-force law (see above)
    pantograph.lift_force.aero.b: -0.6270
    pantograph.lift_force.aero.c: 84.08
speeds_kmh: [300]
analysis: {spans: [5, 11]}
solver: {kind: modal, element_length: 1.0, stop_after_window: true}   # modal: 4.5x faster than FE here (python -m bench.modal_studies seed004)
objective: {output: std, goal: minimise}
parameters:
  - {path: pantograph.upper_frame.mass, bounds: [5, 20], segments: 15}         # m2
  - {path: pantograph.lower_frame.mass, bounds: [3, 20], segments: 15}         # m1
  - {path: pantograph.head.stiffness, bounds: [4000, 14000], segments: 15}     # k3
  - {path: pantograph.upper_frame.stiffness, bounds: [8000, 20000], segments: 15}  # k2
  - {path: pantograph.lower_frame.stiffness, bounds: [0, 200], segments: 15}   # k1
  - {path: pantograph.head.damping, bounds: [0, 100], segments: 7}             # c3
  - {path: pantograph.upper_frame.damping, bounds: [0, 50], segments: 7}       # c2
  - {path: pantograph.lower_frame.damping, bounds: [10, 240], segments: 7}     # c1
options:
  speeds: each
  surrogate: {runs: 320}   # 80 Latin-hypercube designs + 240 by expected improvement, 4 at a time
  descent: {enabled: true, max_iterations: 100}
  constraints: {en50367: false, std_ratio: 0.3, contact_loss: true}
execution: {jobs: 2}
