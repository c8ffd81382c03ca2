# No harm: every controller beside the open loop on the same pushes, at the neck,
# the torso and the pelvis, in 8 directions, from well inside the open loop's
# capacity to beyond it (issue 9). Half-sine pushes of 0.1 s (impulse J = 2·F·T/π:
# 60 N carries 3.8 N·s) and constant pushes held 2 s (20 ms ramps).
# The standing posture survives 5.6–14.4 N·s at the neck, 6.6–16.9 at the torso
# and 12.8–29.1 at the pelvis (8 directions, measured 2026-12-15); a constant
# push with the CoM over the ankle is resisted up to 43.6 N at the neck and
# 82 N at the pelvis (reference/coman/push-bounds.md).
#   poise sweep no-harm --out out/no-harm --figures
# writes out/no-harm/no_harm.json, no_harm.md (every case where a controller
# fell and the open loop stood, and each controller's margin over it) and no_harm.png.
name: no-harm
description: every controller against the open loop on the same pushes, 3 push points x 8 directions, impulsive and sustained
robot: coman
controllers: [open-loop, zmp, attitude, integrated, integrated-ni, compliant, dcm, lqr]
duration_s: 4.0
push:
  peak_n: 100.0
  duration_s: 0.1
  shape: half-sine
  at_s: 1.0
grids:
  - push.body: [neck]
    push.peak_n: [60, 90, 120, 150, 180, 210, 240]
    direction: [0, 45, 90, 135, 180, 225, 270, 315]
  - push.body: [torso]
    push.peak_n: [75, 105, 135, 165, 195, 225, 255, 285]
    direction: [0, 45, 90, 135, 180, 225, 270, 315]
  - push.body: [pelvis]
    push.peak_n: [150, 200, 250, 300, 350, 400, 450, 500]
    direction: [0, 45, 90, 135, 180, 225, 270, 315]
  - push.body: [neck]
    push.shape: [constant]
    push.duration_s: [2.0]
    push.peak_n: [5, 10, 15, 20, 25, 30, 35, 40, 45]
    direction: [0, 90, 180, 270]
    duration_s: [4.5]
  - push.body: [pelvis]
    push.shape: [constant]
    push.duration_s: [2.0]
    push.peak_n: [20, 30, 40, 50, 60, 70, 80, 90]
    direction: [0, 90, 180, 270]
    duration_s: [4.5]
