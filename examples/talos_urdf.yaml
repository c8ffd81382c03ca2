# PAL Robotics' Talos as a user's robot: the URDF that example-robot-data ships
# (pip install 'poise[robots]'), which poise does not ship a spec for. Run it with
#   poise describe --robot examples/talos_urdf.yaml
#   poise run --robot examples/talos_urdf.yaml --controller integrated --push 300,0.1,body=pelvis,at=1
# A URDF has no floor, free joint, servos, sensors or keyframe, so `build` says where
# poise puts them; every name below that the URDF does not have (sole bodies, sites,
# sensors, the keyframe) is created under that name. The built-in robots' spec files,
# src/poise/robot/specs/coman.yaml (an MJCF) and g1.yaml (a URDF), are the other examples.
name: talos
# talos_reduced: 32 joints, the grippers' fingers fixed. Its meshes are
# package://example-robot-data/robots/talos_data/meshes/<part>/<file>, in subfolders, two
# of them named base_link.STL (torso/ and gripper/): poise finds the package above the
# URDF and names those two meshes torso_base_link and gripper_base_link.
model: example-robot-data:talos_data/robots/talos_reduced.urdf
keyframe: stand
pelvis_body: base_link
torso_body: torso_2_link      # after the waist's yaw (torso_1) and pitch (torso_2) joints
imu:
  site: imu                   # a pelvis IMU (the URDF's imu_link is on the torso, which poise does not use)
  quat_sensor: imu_quat
  gyro_sensor: imu_gyro
  acc_sensor: imu_acc
feet:
  left:
    sole_body: left_sole
    sole_site: left_sole_site
    sole_geom: left_sole_geom
    force_sensor: left_ft_force
    torque_sensor: left_ft_torque
    ft_site: left_ft
    ft_height_m: 0.107          # at the ankle axes, where the URDF puts left_sole_link 0.107 m above
    # The bottom of the foot's collision mesh (ankle_X_collision.stl) in the ankle roll
    # link: x from -0.111 to 0.100 m, y +-0.062 m, at z = -0.107 (the URDF's sole frame).
    sole_x_m: [-0.11, 0.10]
    sole_y_m: [-0.062, 0.062]
    # Hip yaw, hip roll, hip pitch, knee, ankle pitch, ankle roll: another order than
    # COMAN's and G1's (pitch, roll, yaw first); any order of six hinges from hip to ankle works.
    leg_joints: [leg_left_1_joint, leg_left_2_joint, leg_left_3_joint,
                 leg_left_4_joint, leg_left_5_joint, leg_left_6_joint]
  right:
    sole_body: right_sole
    sole_site: right_sole_site
    sole_geom: right_sole_geom
    force_sensor: right_ft_force
    torque_sensor: right_ft_torque
    ft_site: right_ft
    ft_height_m: 0.107
    sole_x_m: [-0.11, 0.10]
    sole_y_m: [-0.062, 0.062]
    leg_joints: [leg_right_1_joint, leg_right_2_joint, leg_right_3_joint,
                 leg_right_4_joint, leg_right_5_joint, leg_right_6_joint]
waist_joints: [torso_1_joint, torso_2_joint]   # two, not three: yaw then pitch, pelvis to torso
leg_root_bodies: [leg_left_1_link, leg_right_1_link]
push_points:
  neck: {body: torso_2_link, site: neck_push}
  pelvis: {body: base_link}   # no site: the pelvis's CoM
default_push_point: neck
build:
  # kp = effort / 0.1 rad (the URDF's efforts: hips 100/160/160, knees 300, ankles 160/100,
  # torso 78, arms 44.6 to 3, head 8 and 4, grippers 1 N m), kv = 0.05 s * kp, as the G1.
  # Ankles: 2 x 1600 N m/rad against m g z_c = 90.3 x 9.81 x 0.87 = 770 N m/rad.
  # Armature: a guess (the URDF gives none): 0.1 kg m^2 in the legs and torso (a
  # frameless motor's ~1e-5 kg m^2 through a 100:1 harmonic drive), 0.01 elsewhere.
  drives:
    - {joints: "leg_.*_1_joint", kp: 1000, kv: 50, armature: 0.1}
    - {joints: "leg_.*_[23]_joint", kp: 1600, kv: 80, armature: 0.1}
    - {joints: "leg_.*_4_joint", kp: 3000, kv: 150, armature: 0.1}
    - {joints: "leg_.*_5_joint", kp: 1600, kv: 80, armature: 0.1}
    - {joints: "leg_.*_6_joint", kp: 1000, kv: 50, armature: 0.1}
    - {joints: "torso_[12]_joint", kp: 780, kv: 39, armature: 0.1}
    - {joints: "arm_.*_1_joint", kp: 446.4, kv: 22.32, armature: 0.01}
    - {joints: "arm_.*_2_joint", kp: 223.2, kv: 11.16, armature: 0.01}
    - {joints: "arm_.*_[34]_joint", kp: 178.6, kv: 8.93, armature: 0.01}
    - {joints: "arm_.*_5_joint", kp: 30, kv: 1.5, armature: 0.01}
    - {joints: "arm_.*_[67]_joint", kp: 66, kv: 3.3, armature: 0.01}
    - {joints: "head_1_joint", kp: 80, kv: 4, armature: 0.01}
    - {joints: "head_2_joint", kp: 40, kv: 2, armature: 0.01}
    - {joints: "gripper_.*_joint", kp: 10, kv: 0.5, armature: 0.01}
  soles:
    left: {ankle_body: leg_left_6_link, plane_z_m: -0.107}
    right: {ankle_body: leg_right_6_link, plane_z_m: -0.107}
  imu_pos_m: [0.0, 0.0, 0.0]
  push_sites: {neck_push: [0.0, 0.0, 0.28]}   # in torso_2_link: between the shoulders (0.232) and the head (0.316)
  stand:
    com_height_m: 0.87
    posture: {arm_left_2_joint: 0.2, arm_right_2_joint: -0.2, arm_left_4_joint: -0.6, arm_right_4_joint: -0.6,
              gripper_left_joint: -0.3, gripper_right_joint: -0.3}   # off their limits (0: closed)
    guess: {leg_left_3_joint: -0.3, leg_left_4_joint: 0.6, leg_left_5_joint: -0.3,
            leg_right_3_joint: -0.3, leg_right_4_joint: 0.6, leg_right_5_joint: -0.3}
  collision_meshes: box
