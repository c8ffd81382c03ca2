# Robustness to imperfect sensing, with and without the robust SVD extension,
# against the open loop (issue 10): a delay on every reading (0, 10, 20 ms), with
# and without encoder (0.002 rad) and F/T (5 N) noise, gyro and IMU-angle noise
# always on, two noise seeds: 12 sensing conditions. Three pushes at the neck,
# 0.1 s half sines (the open loop's capacity there is 10.5 N·s forward, 5.7 backward;
# the capture-point bound 12.13 and 6.53 N·s):
#   forward  160 N = 10.19 N·s, 97 % of the open loop's capacity: it stands, so a
#            controller that falls there harms;
#   forward  180 N = 11.46 N·s (109 %), and backward 100 N = 6.37 N·s (112 %): the
#            open loop falls, so a controller that stands rescues.
# The open loop is a row, run under the same sensing (it holds its posture whatever
# it reads: its rows show that its outcome depends on the push alone); robust_strength
# does not apply to it. Every controller run is set against the open loop's on the
# same push, sensing and seed (poise.experiments.versus_open_loop).
# Encoder and F/T noise are switched together (one factor, to keep the study short).
# 3 pushes × 12 conditions × (open loop + zmp, attitude × 2 strengths + I, NI × 3)
# = 396 runs of 4 s (6.7 min on 1 worker of a 2-core shared KVM, 2026-12-15; docs/studies.md).
#   poise sweep sensing --out out/sensing --figures --workers 1
# writes results.sqlite, robustness.png and versus_open_loop.{json,md,png}.
name: sensing
description: controllers against the open loop under neck pushes at and beyond its capacity with sensor noise and delay, robust on and off
robot: coman
duration_s: 4.0
grids:
  - controller: [open-loop]
    push: &pushes
      - {peak_n: 160.0, duration_s: 0.1, shape: half-sine, body: neck, at_s: 1.0, direction_deg: 0.0}
      - {peak_n: 180.0, duration_s: 0.1, shape: half-sine, body: neck, at_s: 1.0, direction_deg: 0.0}
      - {peak_n: 100.0, duration_s: 0.1, shape: half-sine, body: neck, at_s: 1.0, direction_deg: 180.0}
    # gyro 0.005 rad/s: a MEMS gyro's noise at 200 Hz; IMU angle 0.001 rad
    sensors: &sensing
      - {gyro_rad_s: 0.005, imu_angle_rad: 0.001, delay_s: 0.0}
      - {gyro_rad_s: 0.005, imu_angle_rad: 0.001, delay_s: 0.01}
      - {gyro_rad_s: 0.005, imu_angle_rad: 0.001, delay_s: 0.02}
      - {gyro_rad_s: 0.005, imu_angle_rad: 0.001, delay_s: 0.0, encoder_rad: 0.002, force_n: 5.0}
      - {gyro_rad_s: 0.005, imu_angle_rad: 0.001, delay_s: 0.01, encoder_rad: 0.002, force_n: 5.0}
      - {gyro_rad_s: 0.005, imu_angle_rad: 0.001, delay_s: 0.02, encoder_rad: 0.002, force_n: 5.0}
    seed: &seeds [1, 2]
  - controller: [zmp, attitude]      # their defaults: robust 0 (zmp) and 1 (attitude)
    robust_strength: [0.0, 1.0]
    push: *pushes
    sensors: *sensing
    seed: *seeds
  - controller: [integrated, integrated-ni]
    robust_strength: [null, 0.0, 1.0] # null: as shipped, robust 0 in the ZMP loops, 1 in the attitude loops
    push: *pushes
    sensors: *sensing
    seed: *seeds
