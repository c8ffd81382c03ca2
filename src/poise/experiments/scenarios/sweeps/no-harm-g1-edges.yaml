# No harm between the grid's steps on the Unitree G1 (the robots extra): as
# no-harm-edges.yaml, sideways, just past the open loop's grid capacity in
# no-harm-g1.yaml (210 N at the neck, 350 N at the pelvis), in 5 N steps.
#   poise sweep no-harm-g1-edges --out out/no-harm-g1-edges --figures
name: no-harm-g1-edges
description: every controller against the open loop just past the open loop's grid capacity on the G1, sideways, in 5 N steps
robot: g1
controllers: [open-loop, zmp, attitude, integrated, integrated-ni, compliant, dcm, lqr]
duration_s: 4.0
push:
  peak_n: 100.0
  duration_s: 0.1
  shape: half-sine
  at_s: 1.0
grids:
  - push.body: [pelvis]
    push.peak_n: [355, 360, 365]
    direction: [90, 270]
  - push.body: [neck]
    push.peak_n: [215, 220, 225, 230]
    direction: [90, 270]
