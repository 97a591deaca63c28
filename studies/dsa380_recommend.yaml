# Seed 004 section 5.2: one setting for all three speeds. Runs the per-speed optimisations
# of studies/dsa380_optimise.yaml (same model, bounds and options, so every GA and descent
# run comes from the store when that study ran first), then for each parameter tries its
# optimum at each speed and the DSA380 value at every speed's optimum (cost = relative sigma
# increase), keeps the candidate with the lowest worst-case cost (the DSA380 value when it
# costs at most 0.5 % more) and runs the combined setting at every speed.
# Published: recommended set [8.22 kg, 3.00 kg, 14000, 8000, 200, 0.00, 11.90, 240.00],
# sigma 26.27 / 22.70 / 15.53 N at 350 / 300 / 250 km/h (-26.5 / -21.6 / -14.5 % vs DSA380).
#
# Uplift: the dsa380 preset's law static + a v^2 + b v + c passes through the measured mean
# contact forces, but the lower-frame spring (74 N/m) takes k1 x rise off the contact force,
# so the nominal mean lands 3-6 N low. Seed 004 iterates the lifting forces until the mean
# equals the measured one, once, for the DSA380 (section 3.2); here a, b, c are refitted
# once so the nominal DSA380 does (132.59 / 157.50 / 192.18 N against 132.71 / 157.67 /
# 192.39 N, docs/FINDINGS.md), and the law is then held for every design, as seed 004 holds
# the lifting forces (section 4.1).
schema: 1
name: dsa380_recommend
kind: recommend
description: DSA380 one robust setting for 250-350 km/h from the per-speed optima (seed 004 section 5.2)
model:
  catenary: datong-xian-like
  pantograph: dsa380
  overrides:
    catenary.spans.count: 14
    pantograph.lift_force.aero.a: 0.002084    # refitted lift-force law (see above)
    pantograph.lift_force.aero.b: -0.6270
    pantograph.lift_force.aero.c: 84.08
speeds_kmh: [250, 300, 350]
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
  aggregate: worst
  include_nominal: true
  prefer_nominal_within_pct: 0.5
  ga: {population: 100, generations: 20, seed: 1}
  descent: {enabled: true, max_iterations: 100}
  constraints: {en50367: false, std_ratio: 0.3, contact_loss: true}
execution: {jobs: 2}
