# The Unitree G1, poise's built-in `g1`: `--robot g1` reads this file (poise.robot.registry).
# The 29-DOF G1 (rev 1.0, rubber hands, no dexterous hands) of example-robot-data
# (pip install 'poise[robots]'), a URDF with STL meshes and nothing MuJoCo-specific, which
# poise builds into a model at load time, the way tools/build_coman_mjcf.py turned COMAN's
# URDF into assets/coman.xml but in memory (poise.robot.urdf, poise.robot.outfit). A URDF
# has no floor, free joint, servos, sensors or keyframe, so `build` says where poise puts
# them; every name below that the URDF does not have (sole bodies, sites, sensors, the
# keyframe) is created under that name.
#
# This model: 33.34 kg, 29 actuated joints (legs 6 + 6, waist 3, arms 7 + 7), lower body
# (pelvis and legs) 18.19 kg, upper body (waist links, torso, head, arms) 15.16 kg; in the
# `stand` keyframe the CoM is 0.66 m above the soles, over their centre, with the knees
# bent 0.79 rad (hips -0.385, ankles -0.405 rad), the pelvis 0.743 m high.
name: g1
model: example-robot-data:g1_description/urdf/g1_29dof_rev_1_0.urdf   # the other file adds 3-finger hands
keyframe: stand
pelvis_body: pelvis
torso_body: torso_link
imu:
  site: imu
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
    ft_height_m: 0.035          # a virtual ankle F/T sensor at the ankle roll axis
    # The sole: the URDF's foot collision is four 5 mm spheres at x = -0.05 and 0.12,
    # y = +-0.025 (heel) and +-0.03 (toe), z = -0.03 in the ankle roll link; their outer
    # extent is this rectangle, and their bottom (z = -0.035) the sole plane (the foot
    # mesh's own bottom is at -0.0354; its outline, 0.208 x 0.076 m, is the rubber foot
    # including the rounded toe and heel that the spheres leave out).
    sole_x_m: [-0.055, 0.125]
    sole_y_m: [-0.035, 0.035]
    leg_joints: [left_hip_pitch_joint, left_hip_roll_joint, left_hip_yaw_joint,
                 left_knee_joint, left_ankle_pitch_joint, left_ankle_roll_joint]
  right:
    sole_body: right_sole
    sole_site: right_sole_site
    sole_geom: right_sole_geom
    force_sensor: right_ft_force
    torque_sensor: right_ft_torque
    ft_site: right_ft
    ft_height_m: 0.035
    sole_x_m: [-0.055, 0.125]
    sole_y_m: [-0.035, 0.035]
    leg_joints: [right_hip_pitch_joint, right_hip_roll_joint, right_hip_yaw_joint,
                 right_knee_joint, right_ankle_pitch_joint, right_ankle_roll_joint]
waist_joints: [waist_yaw_joint, waist_roll_joint, waist_pitch_joint]
leg_root_bodies: [left_hip_pitch_link, right_hip_pitch_link]
upper_mass_kg: 15.1551   # URDF: waist_yaw_link's subtree (waist links, torso, logo, head, arms, hands)
lower_mass_kg: 18.1860   # URDF: pelvis (with its contour link) and legs
push_points:
  neck: {body: torso_link, site: neck_push}   # neck_push is created by build.push_sites
  pelvis: {body: pelvis}                      # no site: the pelvis's CoM
default_push_point: neck
build:
  # Position servos, first matching regex wins; every hinge must match one. Efforts are
  # the URDF's limits (omitted here: hip pitch and yaw, waist yaw 88 N m; hip roll and
  # knee 139; ankles and waist roll/pitch 35; shoulders, elbows and wrist roll 25; wrist
  # pitch/yaw 5). kp = effort / 0.1 rad uses each motor's full torque at 5.7 deg of
  # error and gives the ankles 2 x 350 = 700 N m/rad, 3.2 x the m g z_c = 33.3 x 9.81 x
  # 0.66 = 216 N m/rad that gravity takes from a robot tipping about its ankles, so the
  # servos hold the standing posture by themselves, as COMAN's (2 x 300 against 150).
  # Unitree's own PD gains (unitree_rl_gym's G1 deployment: hips 100, knee 150, ankles
  # 40 N m/rad, kd 2-4) leave balance to its learned policies: with them poise's open
  # loop fell backward after 4.9 s, unpushed. kv = 0.05 s * kp is the ratio of Unitree's
  # ankle gains (2/40); with the hips and knees it damps the whole-body sway mode
  # (k = 700 - 216 N m/rad, I = m z_c^2 = 14.5 kg m^2, 0.9 Hz) well below critically.
  # Armature: the rotor inertia of the joint's motor reflected through its gear (kg m^2),
  # Unitree's figures as published with BeyondMimic / mjlab's G1: 7520-14 (hip pitch and
  # yaw, waist yaw) 0.01017752; 7520-22 (hip roll, knee) 0.025101925; 5020 (shoulders,
  # elbows, wrist roll) 0.003609725, two of them through the parallel linkage (ankles,
  # waist roll and pitch) 0.00721945; 4010 (wrist pitch and yaw) 0.00425.
  drives:
    - {joints: ".*_hip_pitch_joint", kp: 880, kv: 44, armature: 0.01017752}
    - {joints: ".*_hip_roll_joint", kp: 1390, kv: 69.5, armature: 0.025101925}
    - {joints: ".*_hip_yaw_joint", kp: 880, kv: 44, armature: 0.01017752}
    - {joints: ".*_knee_joint", kp: 1390, kv: 69.5, armature: 0.025101925}
    - {joints: ".*_ankle_(pitch|roll)_joint", kp: 350, kv: 17.5, armature: 0.00721945}
    - {joints: "waist_yaw_joint", kp: 880, kv: 44, armature: 0.01017752}
    - {joints: "waist_(roll|pitch)_joint", kp: 350, kv: 17.5, armature: 0.00721945}
    - {joints: ".*_(shoulder_(pitch|roll|yaw)|elbow|wrist_roll)_joint", kp: 250, kv: 12.5, armature: 0.003609725}
    - {joints: ".*_wrist_(pitch|yaw)_joint", kp: 50, kv: 2.5, armature: 0.00425}
  soles:   # the sole body hangs from the ankle body at (site_x_m, site_y_m, plane_z_m)
    left: {ankle_body: left_ankle_roll_link, plane_z_m: -0.035}
    right: {ankle_body: right_ankle_roll_link, plane_z_m: -0.035}
  imu_pos_m: [0.04525, 0.0, -0.08339]        # in the pelvis: the URDF's imu_in_pelvis frame
  push_sites: {neck_push: [0.0039635, 0.0, 0.30]}   # in the push point's body (torso_link)
  stand:
    com_height_m: 0.66       # the knees bend until the CoM is this high; soles flat on z = 0
    posture: {left_shoulder_roll_joint: 0.2, right_shoulder_roll_joint: -0.2,
              left_elbow_joint: 0.6, right_elbow_joint: 0.6}
    guess: {left_hip_pitch_joint: -0.3, left_knee_joint: 0.6, left_ankle_pitch_joint: -0.3,
            right_hip_pitch_joint: -0.3, right_knee_joint: 0.6, right_ankle_pitch_joint: -0.3}
  collision_meshes: box      # box: each collision mesh becomes the box of its inertia; keep; drop
