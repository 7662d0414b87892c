# g1_29dof_rev_1_0: robot overlay written by `simplan init-robot` on 2026-12-22 (format: docs/robot-overlay.md).
# Every value is a guess, and the comment beside it says what it was based on. Check them.
# Checked: holding `stand` on flat ground, over 5 s of PD hold the centre of mass sank to 99.6% of its start height and the root tilted at most 0.013 rad; at the end the root was at rest.
# Tuned by hand after init-robot (the only change): a `kneel` posture, found by settling a grid of
# 150 hip, knee and ankle pitch angles (`simplan settle --json`) and keeping the one that comes to rest
# upright and stays so when placed pitched by +-0.1 rad; docs/new-robot.md tells how.
urdf: ../../../../shared/robots/unitree_g1/robots/g1_description/g1_29dof_rev_1_0.urdf

geometry:
  max_vertices: 64    # the collision geometry gives 27956 contact vertices, up to 5583 on pelvis_contour_link; each costs time in every step

# kp = max(6 m g l, I (2 pi 5 Hz)^2), kd = 2 sqrt(kp I) (critically damped):
# m g l is the gravity torque per radian the joint meets standing (a leg joint carries the robot
# above it, any other joint its own subtree), I its joint-space inertia at the zero posture.
# armature: URDF has no field for it; 0.01 kg m^2 per 30 kg of robot stands in for a servo's
# reflected rotor inertia (a 1e-5 kg m^2 rotor geared 30:1) and keeps light links (hands) stable
# against contact sized for the robot's weight. Put your servos' own values.
joints:
  left_hip_pitch_joint: {armature: 0.0111, kp: 914, kd: 58.2}    # leg, m g l 46.9, I 0.926, effort limit 88
  left_hip_roll_joint: {armature: 0.0111, kp: 774.4, kd: 49.3}    # leg, m g l 56.7, I 0.785, effort limit 139
  left_hip_yaw_joint: {armature: 0.0111, kp: 493.4, kd: 9.88}    # leg, m g l 82.2, I 0.0494, effort limit 88
  left_knee_joint: {armature: 0.0111, kp: 768.3, kd: 19.7}    # leg, m g l 128, I 0.127, effort limit 139
  left_ankle_pitch_joint: {armature: 0.0111, kp: 1299, kd: 8.5}    # leg, m g l 217, I 0.0139, effort limit 35
  left_ankle_roll_joint: {armature: 0.0111, kp: 1332, kd: 7.83}    # leg, m g l 222, I 0.0115, effort limit 35
  right_hip_pitch_joint: {armature: 0.0111, kp: 914, kd: 58.2}    # leg, m g l 46.9, I 0.926, effort limit 88
  right_hip_roll_joint: {armature: 0.0111, kp: 774.4, kd: 49.3}    # leg, m g l 56.8, I 0.785, effort limit 139
  right_hip_yaw_joint: {armature: 0.0111, kp: 493.5, kd: 9.88}    # leg, m g l 82.2, I 0.0494, effort limit 88
  right_knee_joint: {armature: 0.0111, kp: 768.4, kd: 19.7}    # leg, m g l 128, I 0.127, effort limit 139
  right_ankle_pitch_joint: {armature: 0.0111, kp: 1299, kd: 8.5}    # leg, m g l 217, I 0.0139, effort limit 35
  right_ankle_roll_joint: {armature: 0.0111, kp: 1332, kd: 7.83}    # leg, m g l 222, I 0.0115, effort limit 35
  waist_yaw_joint: {armature: 0.0111, kp: 268.7, kd: 17.1}    # m g l 29.1, I 0.272, effort limit 88
  waist_roll_joint: {armature: 0.0111, kp: 689.1, kd: 43.9}    # m g l 22.9, I 0.698, effort limit 35
  waist_pitch_joint: {armature: 0.0111, kp: 613.1, kd: 39}    # m g l 22.9, I 0.621, effort limit 35
  left_shoulder_pitch_joint: {armature: 0.0111, kp: 139.1, kd: 8.86}    # m g l 5.2, I 0.141, effort limit 25
  left_shoulder_roll_joint: {armature: 0.0111, kp: 90.95, kd: 5.79}    # m g l 4.89, I 0.0922, effort limit 25
  left_shoulder_yaw_joint: {armature: 0.0111, kp: 51.63, kd: 3.29}    # m g l 2.82, I 0.0523, effort limit 25
  left_elbow_joint: {armature: 0.0111, kp: 44.97, kd: 2.86}    # m g l 1.89, I 0.0456, effort limit 25
  left_wrist_roll_joint: {armature: 0.0111, kp: 11.33, kd: 0.721}    # m g l 0.691, I 0.0115, effort limit 25
  left_wrist_pitch_joint: {armature: 0.0111, kp: 15.71, kd: 1}    # m g l 0.401, I 0.0159, effort limit 5
  left_wrist_yaw_joint: {armature: 0.0111, kp: 12.78, kd: 0.814}    # m g l 0.177, I 0.013, effort limit 5
  right_shoulder_pitch_joint: {armature: 0.0111, kp: 139.1, kd: 8.86}    # m g l 5.2, I 0.141, effort limit 25
  right_shoulder_roll_joint: {armature: 0.0111, kp: 90.95, kd: 5.79}    # m g l 4.89, I 0.0922, effort limit 25
  right_shoulder_yaw_joint: {armature: 0.0111, kp: 51.63, kd: 3.29}    # m g l 2.82, I 0.0523, effort limit 25
  right_elbow_joint: {armature: 0.0111, kp: 44.97, kd: 2.86}    # m g l 1.89, I 0.0456, effort limit 25
  right_wrist_roll_joint: {armature: 0.0111, kp: 11.33, kd: 0.721}    # m g l 0.691, I 0.0115, effort limit 25
  right_wrist_pitch_joint: {armature: 0.0111, kp: 15.71, kd: 1}    # m g l 0.401, I 0.0159, effort limit 5
  right_wrist_yaw_joint: {armature: 0.0111, kp: 12.78, kd: 0.814}    # m g l 0.177, I 0.013, effort limit 5

# left/right pairs from the names (l/r, left/right, L/R); signs follow from the axes
mirror:
  - [left_hip_pitch_joint, right_hip_pitch_joint]
  - [left_hip_roll_joint, right_hip_roll_joint]
  - [left_hip_yaw_joint, right_hip_yaw_joint]
  - [left_knee_joint, right_knee_joint]
  - [left_ankle_pitch_joint, right_ankle_pitch_joint]
  - [left_ankle_roll_joint, right_ankle_roll_joint]
  - [left_shoulder_pitch_joint, right_shoulder_pitch_joint]
  - [left_shoulder_roll_joint, right_shoulder_roll_joint]
  - [left_shoulder_yaw_joint, right_shoulder_yaw_joint]
  - [left_elbow_joint, right_elbow_joint]
  - [left_wrist_roll_joint, right_wrist_roll_joint]
  - [left_wrist_pitch_joint, right_wrist_pitch_joint]
  - [left_wrist_yaw_joint, right_wrist_yaw_joint]

feet: {left: left_ankle_roll_link, right: right_ankle_roll_link}    # the lowest links at the zero posture (within 10 mm of the lowest vertex), one on each side

# per link (law: patch): standing, each foot carries half of 33.3 kg and sinks 2 mm;
# kd critically damps that. mu: a rubber sole on a hard floor.
contact:
  law: patch
  default: {kp: 8.18e+04, kd: 2.34e+03, kp_h: 8.18e+04, kd_h: 2.34e+03, mu: 0.8}

# collision: environment_links default to every link off the legs (the chains root -> feet)

postures:
  stand: {}    # the zero posture, checked: it stands
  kneel:       # on both knees and the toes, trunk upright (root pitch 0.005 rad at rest)
    left_hip_pitch_joint: -0.3
    right_hip_pitch_joint: -0.3
    left_knee_joint: 1.9
    right_knee_joint: 1.9
    left_ankle_pitch_joint: 0.52     # the ankle's plantar limit is 0.524
    right_ankle_pitch_joint: 0.52
