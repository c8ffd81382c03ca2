# Robustness of the balance controllers to model mismatch, with and without the
# robust SVD extension, against the open loop (issue 10): the simulated COMAN
# differs from the controllers' model in mass (±30 %), CoM height (±20 %) and
# floor friction (×0.5–2) — the controllers are not told — under two pushes at
# the neck that the nominal open loop does not survive (0.1 s half sines):
#   forward  180 N = 11.46 N·s (the paper's impulse), 109 % of the open loop's
#            capacity (10.5 N·s: it stands 160 N, falls 170 N), 94 % of the
#            capture-point bound at the neck (12.13 N·s);
#   backward 100 N = 6.37 N·s, 112 % of its capacity (5.7 N·s: it stands 90 N),
#            97 % of the bound (6.53 N·s).
# The pushes scale with the simulated mass (126 and 70 N at ×0.7, 234 and 130 N at
# ×1.3): the same change of velocity, the same fraction of a bound that is
# proportional to the mass. At a fixed force the mass factor measured the push,
# not the controllers: at ×0.7 the 180 N push is 135 % of the lighter robot's bound
# and every shipped controller fell, at ×1.3 the open loop stood (docs/studies.md).
# The open loop is a row: one run per push and mismatch (robust_strength does not
# apply to it). Each controller run is set against the open loop's on the same push
# and mismatch (poise.experiments.versus_open_loop): a rescue where it stands and
# the open loop falls, a harm where it falls and the open loop stands.
# 2 pushes × 27 mismatches × (open loop + zmp, attitude × 2 strengths + I, NI × 3)
# = 594 runs of 4 s (10.9 min on 1 worker of a 2-core shared KVM while other jobs
# ran, 2026-12-15; docs/studies.md).
#   poise sweep robustness --out out/robustness --figures --workers 1
# writes results.sqlite, robustness.png and versus_open_loop.{json,md,png}.
name: robustness
description: controllers against the open loop under neck pushes beyond its capacity, scaled with the mass, with mass, CoM-height and friction mismatch, robust on and off
robot: coman
duration_s: 4.0
grids:
  - &nominal
    controller: [open-loop]
    mismatch.mass_scale: [1.0]
    push:
      - {peak_n: 180.0, duration_s: 0.1, shape: half-sine, body: neck, at_s: 1.0, direction_deg: 0.0}
      - {peak_n: 100.0, duration_s: 0.1, shape: half-sine, body: neck, at_s: 1.0, direction_deg: 180.0}
    mismatch.com_height_scale: [0.8, 1.0, 1.2]
    mismatch.friction_scale: [0.5, 1.0, 2.0]
  - &light
    <<: *nominal
    mismatch.mass_scale: [0.7]
    push:
      - {peak_n: 126.0, duration_s: 0.1, shape: half-sine, body: neck, at_s: 1.0, direction_deg: 0.0}
      - {peak_n: 70.0, duration_s: 0.1, shape: half-sine, body: neck, at_s: 1.0, direction_deg: 180.0}
  - &heavy
    <<: *nominal
    mismatch.mass_scale: [1.3]
    push:
      - {peak_n: 234.0, duration_s: 0.1, shape: half-sine, body: neck, at_s: 1.0, direction_deg: 0.0}
      - {peak_n: 130.0, duration_s: 0.1, shape: half-sine, body: neck, at_s: 1.0, direction_deg: 180.0}
  # zmp's and attitude's defaults are robust 0 and robust 1
  - {<<: *nominal, controller: [zmp, attitude], robust_strength: [0.0, 1.0]}
  - {<<: *light, controller: [zmp, attitude], robust_strength: [0.0, 1.0]}
  - {<<: *heavy, controller: [zmp, attitude], robust_strength: [0.0, 1.0]}
  # null: as shipped, robust 0 in the ZMP loops and 1 in the attitude loops
  - {<<: *nominal, controller: [integrated, integrated-ni], robust_strength: [null, 0.0, 1.0]}
  - {<<: *light, controller: [integrated, integrated-ni], robust_strength: [null, 0.0, 1.0]}
  - {<<: *heavy, controller: [integrated, integrated-ni], robust_strength: [null, 0.0, 1.0]}
