# Quickstart (`make demo`): which parameters of the EN 50318:2002 reference pantograph govern
# the contact force on the EN 50318:2002 reference catenary? +-10 % one at a time at 250 and
# 300 km/h on the full 10-span line, every statistic compared with nominal (seed 002 style).
# 30 runs, about a minute on 2 cores.
schema: 1
name: quickstart
kind: oat
description: EN 50318:2002 pantograph, +-10 % one at a time on the reference catenary
model:
  catenary: en50318-2002
  pantograph: en50318-2002
speeds_kmh: [250, 300]
solver: {stop_after_window: true}
objective: {output: std}
parameters:
  - {path: pantograph.lift_force.static}
  - {path: pantograph.head.mass}
  - {path: pantograph.head.stiffness}
  - {path: pantograph.head.damping}
  - {path: pantograph.lower_frame.mass}
  - {path: pantograph.lower_frame.stiffness}
  - {path: pantograph.lower_frame.damping}
options: {steps: [-0.1, 0.1]}
execution: {jobs: 2}
