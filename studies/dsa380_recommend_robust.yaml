# Issue 14: the seed-004 recommendation (studies/dsa380_recommend.yaml) made robust. The
# per-speed optima are those of the nominal line (optima: model: the same model, bounds, GA
# 100 x 20 + descent as dsa380_recommend, so every GA and descent run comes from the store when
# that study ran first); each parameter's candidates (its optimum at each speed, and the DSA380
# value) are then scored by their worst relative sigma increase over 3 speeds x 4 scenarios:
# the nominal Datong-Xi'an-like line, its contact-wire tension +5 % and -5 % (30 kN +- 1.5 kN:
# a tensioning tolerance), and the EN 50318:2002 reference line (another line of the network:
# 60 m spans, CW 20 kN / MW 16 kN, no stitch wire; with this study's 14 spans, analysis spans
# 6-11 and 1 m elements) at 250 and 300 km/h only (its reference speeds): at 350 km/h it runs at
# 80 % of its wave speed (438 km/h, above EN 50119's 70 %), the DSA380 and every candidate lose
# contact there (sigma 54-59 N), so that cell made every candidate infeasible (first run of this
# study, docs/FINDINGS.md). 3 x 3 + 2 = 11 (scenario, speed) cells. Cost in each cell is against
# that speed's optimum run in the same scenario. Result: result.scenario_table (each setting in
# each scenario at each speed), compared with dsa380_recommend in docs/FINDINGS.md.
#
# Uplift: the refitted law of dsa380_recommend held for every design and every scenario
# (docs/FINDINGS.md, seed 004 section 4.1).
schema: 1
name: dsa380_recommend_robust
kind: recommend
description: DSA380 setting for 250-350 km/h robust over contact-wire tension +-5 % and the EN 50318:2002 line (issue 14)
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
scenarios:
  - {name: nominal line}                                  # the study's model: dsa380_recommend's runs
  - {name: CW tension +5 %, overrides: {catenary.contact_wire.tension: 31500.0}}
  - {name: CW tension -5 %, overrides: {catenary.contact_wire.tension: 28500.0}}
  - {name: EN 50318:2002 line, catenary: en50318-2002, speeds_kmh: [250, 300]}   # 60 m spans, CW 20 kN; 14 spans here too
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
  aggregate: worst          # a candidate's worst relative cost over 3 speeds x 4 scenarios
  optima: model             # per-speed optima on the nominal line: dsa380_recommend's GA runs, from the store
  include_nominal: true
  prefer_nominal_within_pct: 0.5
  ga: {population: 100, generations: 20, seed: 1}
  descent: {enabled: true, max_iterations: 100}
  constraints: {en50367: false, std_ratio: 0.3, contact_loss: true}
execution: {jobs: 2}
