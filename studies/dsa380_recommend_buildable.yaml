# Issue 19: the seed-004 recommendation (studies/dsa380_recommend.yaml) for a pantograph one can
# build, on a line with random inputs. Same model, bounds and recommendation rule as
# dsa380_recommend, with:
# - design constraints (workbench/studies/buildable.py, docs/STUDIES.md "Designs one can build"):
#   * static characteristic: the static contact force within +-10 % of the design's static force
#     over +-0.1 m of working height [L: EN 50206-1 has the static force measured over the
#     working range but no source here prints its tolerance; +-10 % over +-0.1 m is a choice of
#     the order of a contact-wire height tolerance, and the DSA380 itself (k_s 72.8 N/m) just
#     meets it: static_force_min -0.56 N]; seed 004's optimum (k1 200, k_s 192 N/m) breaks it;
#   * minimum damping 5 N s/m on the head and upper-frame stages [L: a stage with no damper is
#     not built; 5 N s/m excludes the grid's 0 and is below the DSA380's 11.90 N s/m upper-frame
#     damping]; the lower frame's bound already starts at 10 N s/m;
# - random inputs, as studies/dsa380_irregular.yaml (docs/FINDINGS.md "Real lines"): a 2 mm rms
#   contact-wire irregularity (wavelengths 2-55 m) and 1 mm rms car-body motion (0.5-3 Hz), on
#   4 realisations of each; every design's sigma is the mean over the 4 (its 95 % interval in
#   summary.json); the same 4 lines for every design, so designs are compared on equal terms;
# - the bound flags lead the headline, with one probe run past each bound the recommended
#   setting sits on (what moving that bound would gain).
# GA reduced to 40 x 10 per speed (dsa380_recommend: 100 x 20) to keep the 4 realisations
# affordable: 3 speeds x (400 + descent) designs x 4 realisations, ~6000 runs.
# docs/FINDINGS.md, "Buildable recommendation", compares its setting with seed 004's published set.
schema: 1
name: dsa380_recommend_buildable
kind: recommend
description: DSA380 one setting for 250-350 km/h, buildable (flat static characteristic, damped stages), on 4 realisations of an irregular line (issue 19)
model:
  catenary: datong-xian-like
  pantograph: dsa380
  overrides:
    catenary.spans.count: 14
    pantograph.lift_force.aero.a: 0.002084    # refitted lift-force law (studies/dsa380_recommend.yaml)
    pantograph.lift_force.aero.b: -0.6270
    pantograph.lift_force.aero.c: 84.08
    catenary.irregularity: [{kind: random, rms: 0.002, wavelength_min: 2.0, wavelength_max: 55.0, seed: 1}]
    pantograph.base_motion: [{kind: random, rms: 0.001, frequency_min: 0.5, frequency_max: 3.0, seed: 2}]
    operation.realisations: 4
speeds_kmh: [250, 300, 350]
analysis: {spans: [5, 11]}
solver: {kind: modal, element_length: 1.0, stop_after_window: true}
objective: {output: std, goal: minimise}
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
  aggregate: worst
  include_nominal: true
  prefer_nominal_within_pct: 0.5
  ga: {population: 40, generations: 10, seed: 1}
  descent: {enabled: true, max_iterations: 100}
  constraints:
    en50367: false
    std_ratio: 0.3
    contact_loss: true
    static_characteristic: {working_range: [-0.1, 0.1], tolerance_pct: 10}
    min_damping: {pantograph.head.damping: 5, pantograph.upper_frame.damping: 5}
execution: {jobs: 2}
