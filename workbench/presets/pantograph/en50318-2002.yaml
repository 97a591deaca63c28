# EN 50318:2002 reference pantograph, two masses [L: EN 50318:2002 as usually read; docs/REFERENCES.md].
# The frame carries the spring to the car body, so it is the lower_frame stage.
name: en50318-2002
head: {mass: 7.2, stiffness: 4200.0, damping: 10.0}
lower_frame: {mass: 15.0, stiffness: 50.0, damping: 90.0}
lift_force: {static: 120.0, applied_to: lower_frame}
