# The full seed-004 procedure (GA 100 x 20 + descent) at one speed, 300 km/h: the 300 km/h
# part of studies/dsa380_optimise.yaml on its own (same model, bounds and options, so its
# runs are that study's through the store), about 26 minutes on 2 cores (docs/FINDINGS.md).
#
# Seed 004 (Wu et al. 2022) sections 4-5.1: joint optimisation of eight DSA380 parameters
# (head mass fixed at 7.94 kg) at each of 250/300/350 km/h: 29-bit Gray-coded GA, 100
# individuals x 20 generations, then the basic (grid) descent from the GA's best.
# Objective: sigma of the 0-20 Hz contact force. Seed 004 holds the lifting forces found for
# the DSA380 (section 4.1: "during the process of optimization, the static contact force
# coincided to that of the measured data at the same running speed"; no re-calibration per
# design: its recommended set's mean forces, 182.69 / 149.33 / 128.38 N, differ from the
# measured ones), so no `calibration` block here; the refitted lift-force law below gives the
# measured means for the nominal design. GA then grid descent only, as seed 004: the
# optional pattern search (options.pattern_search) is left off, its default.
# Constraints: only the design bounds in seed 004; here also no contact loss and
# sigma <= 0.3 Fm (both inactive near the optimum, reported if binding). The EN 50367 window
# is off: the measured DSA380 mean at 350 km/h (192.39 N) is above its upper limit
# 0.00097 v^2 + 70 = 188.8 N, and seed 004 checks only the lower limit.
#
# Economical model (docs/FINDINGS.md, "settings"): 14 spans instead of seed 004's 17/20, the
# analysis section spans 6-11 (supports 5..11, 0-based) at every speed, the run ending one
# span after it, 1 m elements; on the FE solver this moves the nominal sigma by 0.69 N
# (3.6 %) at 250 km/h and at most 0.39 N (1.7 %) at 300/350 km/h from 20 spans / spans
# 10-15 / 0.5 m (seed 004's own 20-vs-30-span difference: < 0.2 N). Modal solver (needs solvers/modal/__init__.py).
# Published sigma (N): DSA380 35.72 / 28.94 / 18.17 -> optimum 26.21 / 20.35 / 12.76 at
# 350 / 300 / 250 km/h (-26.6 / -29.7 / -29.8 %).
# Uplift: the dsa380 preset's law static + a v^2 + b v + c passes through the measured mean
# contact forces, but the lower-frame spring (74 N/m) takes k1 x rise off the contact force,
# so the nominal mean lands 3-6 N low. Seed 004 iterates the lifting forces until the mean
# equals the measured one, once, for the DSA380 (section 3.2); here a, b, c are refitted
# once so the nominal DSA380 does (132.59 / 157.50 / 192.18 N against 132.71 / 157.67 /
# 192.39 N, docs/FINDINGS.md), and the law is then held for every design, as seed 004 holds
# the lifting forces (section 4.1).
schema: 1
name: dsa380_optimise_fe300
kind: optimise
description: DSA380 GA 100 x 20 + descent at 300 km/h only, FE solver (one speed of dsa380_optimise)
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
solver: {kind: fe, element_length: 1.0, stop_after_window: true}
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
  ga: {population: 100, generations: 20, seed: 1}
  descent: {enabled: true, max_iterations: 100}
  constraints: {en50367: false, std_ratio: 0.3, contact_loss: true}
execution: {jobs: 2}
