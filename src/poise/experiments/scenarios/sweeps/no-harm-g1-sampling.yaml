# No harm for the whole-body predictive-sampling baseline (issue 14) on the
# Unitree G1 (the robots extra): the part of the G1's no-harm grid
# (no-harm-g1.yaml) a 2-core machine runs in well under an hour: 0.1 s half
# sines at the neck in 4 directions, from inside the open loop's capacity
# (6.9–13.8 N·s there; 90 N carries 5.7 N·s) to beyond it, and 2 s held pushes
# at the neck. The other controllers' rows on the same pushes are in
# docs/no-harm/g1.json.
#   poise sweep no-harm-g1-sampling --out out/no-harm-g1-sampling --figures --workers 2
name: no-harm-g1-sampling
description: predictive sampling against the open loop on the G1's neck pushes, 4 directions, impulsive and sustained
robot: g1
controllers: [open-loop, predictive-sampling]
duration_s: 4.0
push:
  peak_n: 100.0
  duration_s: 0.1
  shape: half-sine
  at_s: 1.0
grids:
  - push.body: [neck]
    push.peak_n: [90, 120, 150, 180, 210, 240, 270]
    direction: [0, 90, 180, 270]
  - push.body: [neck]
    push.shape: [constant]
    push.duration_s: [2.0]
    push.peak_n: [10, 15, 20, 30]
    direction: [0, 180]
    duration_s: [4.5]
