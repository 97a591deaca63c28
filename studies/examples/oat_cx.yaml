# Seed 002 style: +-10 % one at a time on the Faiveley CX pantograph at 250 and 300 km/h,
# every output compared with nominal. A 6-span EN 50318 catenary keeps it to ~1 minute.
schema: 1
kind: oat
description: CX pantograph, +-10 % one at a time (seed 002)
model:
  catenary: en50318-2002
  pantograph: cx
  overrides: {catenary.spans.count: 6}
speeds_kmh: [250, 300]
objective: {output: std}
parameters:
  - {path: pantograph.head.mass}
  - {path: pantograph.head.stiffness}
  - {path: pantograph.head.damping}
  - {path: pantograph.upper_frame.mass}
  - {path: pantograph.upper_frame.stiffness}
  - {path: pantograph.lower_frame.damping}
  - {path: pantograph.lift_force.static}
options: {steps: [-0.1, 0.1]}
execution: {jobs: 2}
