# Which catenary parameters govern the DSA380's contact force on a high-speed line?
# +-10 % one at a time on the contact-wire tension, the messenger tension and the dropper
# stiffness of the stitched Datong-Xi'an-like line (20 x 50 m, seed 004's), at 250, 300 and
# 350 km/h, statistics over the middle two spans.
# 3 speeds x (1 + 3 x 2) = 21 runs on 7 catenaries, 3 runs each: solver auto runs them on FE,
# where a modal analysis per catenary (~11 s here) would not pay. 26 s cold on 2 cores against
# 60 s with kind: modal (docs/PERFORMANCE.md). studies/catenary_oat.yaml asks the same of the
# EN 50318:2002 reference line.
schema: 1
name: dsa380_catenary_oat
kind: oat
description: Datong-Xi'an-like line, DSA380, +-10 % one at a time on tensions and dropper stiffness
model:
  catenary: datong-xian-like
  pantograph: dsa380
speeds_kmh: [250, 300, 350]
solver: {kind: auto, stop_after_window: true}
objective: {output: std}
parameters:
  - {path: catenary.contact_wire.tension}
  - {path: catenary.messenger_wire.tension}
  - {path: catenary.droppers.stiffness}
options: {steps: [-0.1, 0.1]}
execution: {jobs: 2}
