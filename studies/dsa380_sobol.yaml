# Beyond seed 004: Sobol' indices (first order S1 and total ST, bootstrap intervals) of sigma
# and of the mean and minimum contact force for the eight DSA380 design parameters over
# seed 004's design bounds, at 300 km/h; the convergence of the indices against n
# (16, 32, 64, 128) comes from the same runs. Seed 004's +-1 % ranking (studies/
# dsa380_local.yaml) is local; this one is global over the whole design box.
# Model as studies/dsa380_optimise.yaml (14 spans, modal solver). n (k + 2) = 128 x 10 = 1280
# runs (16 minutes on 2 cores with FE, see docs/FINDINGS.md for the modal time); raise n to 256 for tighter intervals (the first 1280
# runs are the same).
# Uplift: the dsa380 preset's law static + a v^2 + b v + c passes through the measured mean
# contact forces, but the lower-frame spring (74 N/m) takes k1 x rise off the contact force,
# so the nominal mean lands 3-6 N low. Seed 004 iterates the lifting forces until the mean
# equals the measured one, once, for the DSA380 (section 3.2); here a, b, c are refitted
# once so the nominal DSA380 does (132.59 / 157.50 / 192.18 N against 132.71 / 157.67 /
# 192.39 N, docs/FINDINGS.md), and the law is then held for every design, as seed 004 holds
# the lifting forces (section 4.1).
schema: 1
name: dsa380_sobol
kind: sobol
description: Sobol' indices of the eight DSA380 parameters at 300 km/h, with convergence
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
options: {n: 128, second_order: false, seed: 1, convergence: [16, 32, 64, 128]}
execution: {jobs: 2}
