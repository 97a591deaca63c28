# studies/dsa380_sobol.yaml from a polynomial chaos (docs/SURROGATES.md): the same model,
# parameters, bounds and outputs, with the indices from a hybrid-LARS chaos fitted to 128 runs
# (a scrambled Sobol' design) instead of Saltelli's n (k + 2) = 1280: a tenth of the runs.  The
# headline and summary give each output's leave-one-out Q2; compare the indices with the plain
# study's (both at 300 km/h).  Model notes: see studies/dsa380_sobol.yaml.
schema: 1
name: dsa380_sobol_surrogate
kind: sobol
description: Sobol' indices of the eight DSA380 parameters at 300 km/h from a polynomial chaos on 128 runs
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
objective: {output: std}
outputs: [std, mean, min]
parameters:
  - {path: pantograph.upper_frame.mass, bounds: [5, 20]}
  - {path: pantograph.lower_frame.mass, bounds: [3, 20]}
  - {path: pantograph.head.stiffness, bounds: [4000, 14000]}
  - {path: pantograph.upper_frame.stiffness, bounds: [8000, 20000]}
  - {path: pantograph.lower_frame.stiffness, bounds: [0, 200]}
  - {path: pantograph.head.damping, bounds: [0, 100]}
  - {path: pantograph.upper_frame.damping, bounds: [0, 50]}
  - {path: pantograph.lower_frame.damping, bounds: [10, 240]}
options: {surrogate: {runs: 128}, second_order: false, seed: 1}
execution: {jobs: 2}
