# Seed 000 (Xu, Li, Lei, Liu 2024) Figs. 3-4: sensitivity of the mean and sigma of the
# leading pantograph's contact force to the two parameters of the simplified stitch-wire
# model (stitch wire folded into the messenger, held by two spring-dampers d_S apart, each
# of stiffness K'_s), nominal d_S = 19 m, K'_s = 7e5 N/m for an 18 m stitch wire.
# Claims: sigma and the mean converge to the directly modelled (FE) values at d_S = 19 m and
# once K'_s >= 7e5 N/m. On this stand-in line the K'_s convergence is reproduced, the d_S = 19 m
# minimum is not (docs/FINDINGS.md).
#
# Stand-in line: EN 50318:2018's stitched catenary is not public; the stitched
# datong-xian-like preset (18 m stitch wire, as in EN 50318:2018) stands in, with two DSA380
# pantographs 200 m apart at 275 and 320 km/h (seed 000's speeds and double pantograph).
# Its "standard values" are the same line with the stitch wire modelled directly
# (docs/FINDINGS.md gives the command). oat applies one list of relative steps to every
# parameter: K'_s = 7e5 x (1 + step) = 7e3 .. 1.4e6 N/m, d_S = 19 x (1 + step) = 0.19 ..
# 38 m (relative steps above +1.1 would put d_S beyond its 40 m bound).
# 2 speeds x (1 + 2 x 8) = 34 runs on 17 catenaries, 2 each: solver auto runs them on FE
# (41 s cold on 2 cores; 92 s with kind: modal, one modal analysis per catenary;
# docs/PERFORMANCE.md).
# Seed 000's values belong to its own line: `python -m workbench stitch-calibrate --catenary
# datong-xian-like` does seed 000's pre-analysis for this one (d_S 23.31 m, K'_s 1589 N/m;
# leading sigma then within 4.5 % of the direct stitch wire's, docs/FINDINGS.md); set those as the
# two overrides below to sweep around the calibrated point instead.
schema: 1
name: stitch_model
kind: oat
description: Seed-000 stitch-wire model, sensitivity to d_S and K'_s
model:
  catenary: datong-xian-like
  pantograph: dsa380
  overrides:             # leaf by leaf: a mapping-valued override would be mutated by the
    catenary.stitch_simplification.spacing: 19.0        # parameters' dotted overrides
    catenary.stitch_simplification.stiffness: 700000.0  # (workbench/config/load.py, reported)
    catenary.stitch_simplification.damping: 0.0
speeds_kmh: [275, 320]
pantographs: {count: 2, spacing: 200}
analysis: {spans: [9, 15]}
solver: {kind: auto, stop_after_window: true}
objective: {output: std, pantograph: leading}
parameters:
  - {path: catenary.stitch_simplification.spacing}     # d_S [m]
  - {path: catenary.stitch_simplification.stiffness}   # K'_s [N/m]
options: {steps: [-0.99, -0.9, -0.5, -0.1, -0.05, 0.05, 0.1, 1.0]}
execution: {jobs: 2}
