# Seed 001: the metro pantograph (seed 001 Table 5, preset metro-3mass) on a rigid
# (conductor-rail) catenary (preset metro-rigid: aluminium profile + Cu-Ag contact wire as one
# Euler-Bernoulli beam on hanging points, seed 001's materials; section, hanger stiffness and
# span chosen there and marked uncertain), at 20-120 km/h, +-10 % one at a time on the head,
# the frame, the lower damping, the static force, the hanger stiffness and the hanging-point
# spacing (seed 001: 6-12 m). Outputs: the 0-20 Hz contact-force statistics.
#
# The strip-damping question: seed 001's strip modes (116-1431 Hz) and its damping treatment
# belong to a flexible strip; the lumped head here is rigid and the statistics are filtered
# at 20 Hz, so this study cannot answer it (docs/FINDINGS.md says what it can). The head
# damping c (head -> frame) is 0 in seed 001's Table 5, so a relative step cannot vary it.
# Needs the rigid catenary (modal solver): 6 speeds x (1 + 8 x 2) = 102 runs.
schema: 1
name: metro_rigid
kind: oat
description: Metro pantograph on a rigid catenary, 20-120 km/h, +-10 % one at a time (seed 001)
model:
  catenary: metro-rigid
  pantograph: metro-3mass
speeds_kmh: [20, 40, 60, 80, 100, 120]
analysis: {spans: [2, 23]}
solver: {kind: modal, cutoff_hz: 200, stop_after_window: true}
objective: {output: std}
parameters:
  - {path: pantograph.lift_force.static}
  - {path: pantograph.head.mass}               # m1 11 kg
  - {path: pantograph.head.stiffness}          # k1 13300 N/m
  - {path: pantograph.upper_frame.mass}        # m2 10 kg
  - {path: pantograph.upper_frame.stiffness}   # k2 7540 N/m
  - {path: pantograph.lower_frame.damping}     # c3 120 N s/m
  - {path: catenary.rigid.hangers.stiffness}   # 5e6 N/m (uncertain)
  - {path: catenary.spans.length}              # hanging-point spacing 10 m
options: {steps: [-0.1, 0.1]}
execution: {jobs: 2}
