# No harm with stiff joints (the paper's assumption, `actuation: stiff`): every
# controller beside the open loop on 0.1 s half-sine pushes at COMAN's neck,
# the paper's push point, in 8 directions, from 30 N (a push every controller
# should stand) to beyond the open loop's capacity. With stiff joints I and NI
# once fell from 30 N backward and 60 N forward (issue 10).
#   poise sweep no-harm-stiff --out out/no-harm-stiff --figures
# writes out/no-harm-stiff/no_harm.{json,md,png}, as no-harm.yaml does.
name: no-harm-stiff
description: every controller against the open loop with stiff joints, neck pushes in 8 directions
robot: coman
actuation: stiff
controllers: [open-loop, zmp, attitude, integrated, integrated-ni, compliant, dcm, lqr]
duration_s: 4.0
push:
  peak_n: 100.0
  duration_s: 0.1
  shape: half-sine
  at_s: 1.0
grids:
  - push.body: [neck]
    push.peak_n: [30, 60, 90, 120, 150, 180, 210, 240]
    direction: [0, 45, 90, 135, 180, 225, 270, 315]
