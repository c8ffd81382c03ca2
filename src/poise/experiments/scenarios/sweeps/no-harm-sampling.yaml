# No harm for the whole-body predictive-sampling baseline (issue 14), on the part
# of COMAN's no-harm grid (no-harm.yaml) a 2-core machine can run in about two
# hours: 0.1 s half sines at the neck, the torso and the pelvis in 4 directions,
# from inside the open loop's capacity (neck 5.6–14.4 N·s, torso 6.6–16.9, pelvis
# 12.8–29.1; 90 N at the neck carries 5.7 N·s) to beyond it, and the 2 s held
# pushes at the neck and the pelvis, forward and backward. The planner runs ~14x
# slower than real time here (README: "A whole-body baseline"); the other
# controllers' rows on the same pushes are in docs/no-harm/coman.json.
#   poise sweep no-harm-sampling --out out/no-harm-sampling --figures --workers 2
name: no-harm-sampling
description: predictive sampling against the open loop on COMAN's neck, torso and pelvis pushes, 4 directions, impulsive and sustained
robot: coman
controllers: [open-loop, predictive-sampling]
duration_s: 4.0
push:
  peak_n: 100.0
  duration_s: 0.1
  shape: half-sine
  at_s: 1.0
grids:
  - push.body: [neck]
    push.peak_n: [90, 120, 150, 180]
    direction: [0, 90, 180, 270]
  - push.body: [neck]
    push.shape: [constant]
    push.duration_s: [2.0]
    push.peak_n: [20, 25, 30]
    direction: [0, 180]
    duration_s: [4.5]
  - push.body: [torso]
    push.peak_n: [105, 135, 165, 195, 225]
    direction: [0, 90, 180, 270]
  - push.body: [pelvis]
    push.peak_n: [150, 200, 250, 300, 350, 400]
    direction: [0, 90, 180, 270]
  - push.body: [pelvis]
    push.shape: [constant]
    push.duration_s: [2.0]
    push.peak_n: [20, 30, 40, 50, 60, 70]
    direction: [0, 180]
    duration_s: [4.5]
