# Metro pantograph for the rigid catenary [S: seed 001, Table 5]. Seed 001 calls the
# head m1 and the lower arm m3, with k3/c3 to the vehicle roof; F0 acts on the lower arm.
# Static lift force F0 is not printed in seed 001: 120 N is the usual metro value (uncertain).
name: metro-3mass
head: {mass: 11.0, stiffness: 13300.0, damping: 0.0}
upper_frame: {mass: 10.0, stiffness: 7540.0, damping: 0.0}
lower_frame: {mass: 12.0, stiffness: 3500.0, damping: 120.0}
lift_force: {static: 120.0, applied_to: lower_frame}
