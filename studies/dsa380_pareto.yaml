# Beyond seed 004: the trade-off between sigma at 250 km/h and sigma at 350 km/h for the eight
# DSA380 design parameters (issue 14). Seed 004 optimises each speed on its own and then picks
# one compromise by hand (section 5.2, studies/dsa380_recommend.yaml); the Pareto front shows
# every compromise at once: how much sigma at 350 km/h a setting must give up for sigma at
# 250 km/h, and where the seed-004 recommendation and this workbench's sit against it.
#
# Same model, bounds, Gray coding (29 bits) and constraints as studies/dsa380_optimise.yaml
# (14 spans, analysis spans 6-11, 1 m elements, modal solver, refitted lift-force law held for
# every design; sigma <= 0.3 Fm, no contact loss; EN 50367 window off as there). NSGA-II with
# seed 004's GA size, 100 individuals x 20 generations = 2000 designs x 2 speeds = 4000 runs
# (sized to run cold in well under 15 minutes on 2 cores, docs/FINDINGS.md).
# Compared designs (options.compare): seed 004's recommended set X*_DSA380 (section 5.2),
# this workbench's recommendation and its per-speed optima at 250 and 350 km/h
# (docs/FINDINGS.md, studies/dsa380_recommend.yaml; grid values written out exactly).
#
# Uplift: the dsa380 preset's law static + a v^2 + b v + c passes through the measured mean
# contact forces, but the lower-frame spring (74 N/m) takes k1 x rise off the contact force,
# so the nominal mean lands 3-6 N low. Seed 004 iterates the lifting forces until the mean
# equals the measured one, once, for the DSA380 (section 3.2); here a, b, c are refitted
# once so the nominal DSA380 does (docs/FINDINGS.md), and the law is then held for every
# design, as seed 004 holds the lifting forces (section 4.1).
schema: 1
name: dsa380_pareto
kind: pareto
description: DSA380 Pareto front of sigma at 250 km/h against sigma at 350 km/h (NSGA-II, beyond seed 004)
model:
  catenary: datong-xian-like
  pantograph: dsa380
  overrides:
    catenary.spans.count: 14
    pantograph.lift_force.aero.a: 0.002084    # refitted lift-force law (see above)
    pantograph.lift_force.aero.b: -0.6270
    pantograph.lift_force.aero.c: 84.08
speeds_kmh: [250, 350]
analysis: {spans: [5, 11]}
solver: {kind: modal, element_length: 1.0, stop_after_window: true}   # modal: 4.5x faster than FE here (python -m bench.modal_studies seed004)
objective: {output: std}
objectives:
  - {output: std, speed: 250, label: "sigma @ 250 km/h"}
  - {output: std, speed: 350, label: "sigma @ 350 km/h"}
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
  ga: {population: 100, generations: 20, seed: 1}
  constraints: {en50367: false, std_ratio: 0.3, contact_loss: true}
  compare:
    - name: seed 004 X*_DSA380
      parameters: {pantograph.upper_frame.mass: 8.22, pantograph.lower_frame.mass: 3.00,
                   pantograph.head.stiffness: 14000, pantograph.upper_frame.stiffness: 8000,
                   pantograph.lower_frame.stiffness: 200, pantograph.head.damping: 0.0,
                   pantograph.upper_frame.damping: 11.90, pantograph.lower_frame.damping: 240}
    - name: workbench recommendation (dsa380_recommend)
      parameters: {pantograph.upper_frame.mass: 8.0, pantograph.lower_frame.mass: 5.90,
                   pantograph.head.stiffness: 14000, pantograph.upper_frame.stiffness: 8000,
                   pantograph.lower_frame.stiffness: 200, pantograph.head.damping: 14.285714285714286,
                   pantograph.upper_frame.damping: 0.0, pantograph.lower_frame.damping: 240}
    - name: workbench optimum 250 km/h
      parameters: {pantograph.upper_frame.mass: 8.0, pantograph.lower_frame.mass: 7.533333333333333,
                   pantograph.head.stiffness: 14000, pantograph.upper_frame.stiffness: 8000,
                   pantograph.lower_frame.stiffness: 200, pantograph.head.damping: 0.0,
                   pantograph.upper_frame.damping: 7.142857142857143, pantograph.lower_frame.damping: 240}
    - name: workbench optimum 350 km/h
      parameters: {pantograph.upper_frame.mass: 5.0, pantograph.lower_frame.mass: 3.0,
                   pantograph.head.stiffness: 10000, pantograph.upper_frame.stiffness: 8000,
                   pantograph.lower_frame.stiffness: 200, pantograph.head.damping: 0.0,
                   pantograph.upper_frame.damping: 0.0, pantograph.lower_frame.damping: 240}
execution: {jobs: 2}
