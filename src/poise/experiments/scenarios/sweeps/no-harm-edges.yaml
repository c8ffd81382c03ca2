# No harm between the grid's steps (issue 9): the no-harm study (no-harm.yaml)
# steps its peaks 30-50 N apart, so a controller that falls one small step
# before the open loop does is not seen there. This study pushes COMAN in
# 5-10 N steps just past the open loop's grid capacity in the four main
# directions at the neck (150 N forward and sideways, 90 N backward) and the
# pelvis (350 N forward, 300 N sideways, 200 N backward), where the open
# loop still stands some and falls the rest.
#   poise sweep no-harm-edges --out out/no-harm-edges --figures
name: no-harm-edges
description: every controller against the open loop just past the open loop's grid capacity on COMAN, in 5-10 N steps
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
    push.peak_n: [155, 160, 165, 170, 175]
    direction: [0, 90, 270]
  - push.body: [neck]
    push.peak_n: [95, 100, 105, 110, 115]
    direction: [180]
  - push.body: [pelvis]
    push.peak_n: [310, 320, 330, 340]
    direction: [90, 270]
  - push.body: [pelvis]
    push.peak_n: [360, 370, 380, 390]
    direction: [0]
  - push.body: [pelvis]
    push.peak_n: [210, 220, 230, 240]
    direction: [180]
