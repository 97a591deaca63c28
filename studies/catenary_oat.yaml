# Which catenary parameters govern the contact force on the EN 50318:2002 reference line?
# +-10 % one at a time on the contact-wire tension, the messenger tension and the dropper
# stiffness, at 200, 250 and 300 km/h, with the EN 50318:2002 reference pantograph.
# 3 speeds x (1 + 3 x 2) = 21 runs on 7 catenaries, 3 runs each: solver auto runs them on FE,
# where a modal analysis per catenary would not pay (docs/PERFORMANCE.md gives the timings of
# auto, fe and modal on this study).
schema: 1
name: catenary_oat
kind: oat
description: EN 50318:2002 catenary, +-10 % one at a time on tensions and dropper stiffness
model:
  catenary: en50318-2002
  pantograph: en50318-2002
speeds_kmh: [200, 250, 300]
solver: {kind: auto, stop_after_window: true}
objective: {output: std}
parameters:
  - {path: catenary.contact_wire.tension}
  - {path: catenary.messenger_wire.tension}
  - {path: catenary.droppers.stiffness}
options: {steps: [-0.1, 0.1]}
execution: {jobs: 2}
