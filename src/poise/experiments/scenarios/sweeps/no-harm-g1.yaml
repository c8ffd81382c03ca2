# No harm on the Unitree G1 (the robots extra): the no-harm study of COMAN
# (no-harm.yaml) on the G1's push points, the neck and the pelvis, with its
# magnitudes. The standing G1 survives 6.9–13.8 N·s at the neck and 13.1–22.5
# at the pelvis (4 directions, measured 2026-12-15).
#   poise sweep no-harm-g1 --out out/no-harm-g1 --figures
name: no-harm-g1
description: every controller against the open loop on the same pushes on the G1, neck and pelvis x 8 directions, impulsive and sustained
robot: g1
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
  - push.body: [pelvis]
    push.peak_n: [150, 200, 250, 300, 350, 400]
    direction: [0, 45, 90, 135, 180, 225, 270, 315]
  - push.body: [neck]
    push.shape: [constant]
    push.duration_s: [2.0]
    push.peak_n: [5, 10, 15, 20, 25, 30, 35, 40]
    direction: [0, 90, 180, 270]
    duration_s: [4.5]
  - push.body: [pelvis]
    push.shape: [constant]
    push.duration_s: [2.0]
    push.peak_n: [20, 30, 40, 50, 60, 70, 80]
    direction: [0, 90, 180, 270]
    duration_s: [4.5]
