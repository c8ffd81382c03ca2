# No harm for the whole-body predictive-sampling baseline (issue 14), on the part
# of COMAN's no-harm grid (no-harm.yaml) a 2-core machine can run in about an hour:
# 0.1 s half sines at the neck in 4 directions, from inside the open loop's
# capacity (5.6–14.4 N·s there; 90 N carries 5.7 N·s) to beyond it, and the
# 2 s held pushes at the neck. The planner runs ~14x slower than real time here
# (README: "A whole-body baseline"); the other controllers' rows on the same
# pushes are in docs/no-harm/coman.json.
#   poise sweep no-harm-sampling --out out/no-harm-sampling --figures --workers 2
name: no-harm-sampling
description: predictive sampling against the open loop on COMAN's neck pushes, 4 directions, impulsive and sustained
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
