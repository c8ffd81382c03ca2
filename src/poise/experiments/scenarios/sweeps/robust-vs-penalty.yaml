# Does the robust SVD extension do anything a move penalty does not? Every EPSAC
# controller three ways (robust_mode): robust (the extension at strength 1 in every
# loop), nominal (strength 0), and matched (the nominal G with the move penalty λ
# that gives each loop the robust loop's first move, poise.epsac.matched_weight),
# beside the open loop on the same push and condition. The pushes straddle the
# open loop's capacity at the neck forward (≈ 10.3 N·s: it stands 160 N and falls
# at 180 N, half-sine 0.1 s); the conditions: none, mass ×0.8 and ×1.2, CoM height
# ×0.9 and ×1.1 (the controllers are not told), sensor noise, a 10 or 20 ms delay.
# (4 controllers × 3 modes + the open loop) × 3 peaks × 8 conditions = 312 runs of 4 s
# (~7 min on one worker).
#   poise sweep robust-vs-penalty --out out/robust-vs-penalty --figures --workers 1
# writes robust_vs_penalty.{md,json,png}: the loops' σ, first-move gains and matched λ,
# and each variant's survival against the open loop, pitch, CoM and settling.
name: robust-vs-penalty
description: robust vs nominal vs lambda-matched nominal EPSAC against the open loop, under mismatch, noise and delay
robot: coman
duration_s: 4.0
push:
  peak_n: 180.0
  duration_s: 0.1
  shape: half-sine
  body: neck
  direction_deg: 0.0
  at_s: 1.0
grids:
  - controller: [zmp, attitude, integrated, integrated-ni]
    robust_mode: [robust, nominal, matched]
    peak: [160, 180, 200]
    mismatch: [{}, {mass_scale: 0.8}, {mass_scale: 1.2}, {com_height_scale: 0.9}, {com_height_scale: 1.1}]
  - controller: [zmp, attitude, integrated, integrated-ni]
    robust_mode: [robust, nominal, matched]
    peak: [160, 180, 200]
    sensors:
      - {encoder_rad: 0.002, gyro_rad_s: 0.005, imu_angle_rad: 0.001, force_n: 5.0}  # sensing.yaml's levels
      - {delay_s: 0.01}
      - {delay_s: 0.02}
    seed: [1]
  - controller: [open-loop]
    peak: [160, 180, 200]
    mismatch: [{}, {mass_scale: 0.8}, {mass_scale: 1.2}, {com_height_scale: 0.9}, {com_height_scale: 1.1}]
  - controller: [open-loop]
    peak: [160, 180, 200]
    sensors:
      - {encoder_rad: 0.002, gyro_rad_s: 0.005, imu_angle_rad: 0.001, force_n: 5.0}
      - {delay_s: 0.01}
      - {delay_s: 0.02}
    seed: [1]
