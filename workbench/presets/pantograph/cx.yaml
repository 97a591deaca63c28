# Faiveley CX, three masses [S: seed 002 (Pombo, Ambrosio, Pereira), seed 003].
# Seeds 002/003 number bodies 1 (car body) .. 4 (head). The 1 N/m lower spring carries
# the weight through a long free length: the lifting device acts as a near-constant force.
# Static lift force 170 N (seed 002; seed 003 uses 200 N on the head).
name: cx
head: {mass: 8.5, stiffness: 6045.0, damping: 10.0}
upper_frame: {mass: 4.63, stiffness: 5400.0, damping: 5.0}
lower_frame: {mass: 4.8, stiffness: 1.0, damping: 32.0}
lift_force: {static: 170.0, applied_to: lower_frame}
