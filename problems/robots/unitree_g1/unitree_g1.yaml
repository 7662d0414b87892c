# g1_29dof_rev_1_0: robot overlay written by `simplan init-robot` on 2026-12-24 (format: docs/robot-overlay.md).
# Every value is a guess, and the comment beside it says what it was based on. Check them.
# Checked: holding `stand` on flat ground, over 5 s of PD hold the centre of mass sank to 99.6% of its start height and the root tilted at most 0.014 rad; at the end the root was at rest.
# Servos: under explicit PD at 1 ms the gains' largest mode is 2 of the bound 4 (stable).
# Tuned by hand after init-robot (the only change): a `kneel` posture, found by settling a grid of
# 150 hip, knee and ankle pitch angles (`simplan settle --json`) and keeping the one that comes to rest
# upright and stays so when placed pitched by +-0.1 rad; docs/new-robot.md tells how. The armature
# floor init-robot chose (0.0111 kg m^2) is about MuJoCo Menagerie's G1 value (0.01).
urdf: ../../../../shared/robots/unitree_g1/robots/g1_description/g1_29dof_rev_1_0.urdf

geometry:
  max_vertices: 64    # the collision geometry gives 27956 contact vertices, up to 5583 on pelvis_contour_link; each costs time in every step

# kp = max(6 m g l, I (2 pi 5 Hz)^2), kd = 2 sqrt(kp I) (critically damped):
# m g l is the gravity torque per radian the joint meets standing (a leg joint carries the robot
# above it, any other joint its own subtree), I its joint-space inertia at the zero posture;
# kd damps I and, on a leg, the inertia of the part it carries standing (m r^2, 'carried'),
# but is held where servos closing their loops every 1 ms stay stable with half a margin
# (the largest generalized eigenvalue of (dt^2 Kp + 2 dt Kd, M) at most 2; I free is the inertia
# a joint meets with every other joint and the root free; 'held from' gives the kd it wanted):
# MuJoCo's PD and a real servo are explicit at dt, and past the bound they chatter and fall.
# armature: URDF has no field for it; 0.01 kg m^2 per 30 kg of robot stands in for a servo's
# reflected rotor inertia (a 1e-5 kg m^2 rotor geared 30:1) and keeps light links (hands) stable
# against contact sized for the robot's weight. Put your servos' own values (--armature):
# the servo bound on kd grows with them.
joints:
  left_hip_pitch_joint: {armature: 0.0111, kp: 914, kd: 21.4}    # leg, m g l 46.9, I 0.926, carried 1.12, kd held from 86.6 (I free 0.056), effort limit 88
  left_hip_roll_joint: {armature: 0.0111, kp: 774.4, kd: 49.2}    # leg, m g l 56.7, I 0.785, carried 1.46, kd held from 83.4 (I free 0.129), effort limit 139
  left_hip_yaw_joint: {armature: 0.0111, kp: 493.4, kd: 6.8}    # leg, m g l 82.2, I 0.0494, carried 0.361, kd held from 28.5 (I free 0.0179), effort limit 88
  left_knee_joint: {armature: 0.0111, kp: 768.3, kd: 16.3}    # leg, m g l 128, I 0.127, carried 5.67, kd held from 133 (I free 0.0427), effort limit 139
  left_ankle_pitch_joint: {armature: 0.0111, kp: 1299, kd: 4.95}    # leg, m g l 217, I 0.0139, carried 14.8, kd held from 277 (I free 0.0132), effort limit 35
  left_ankle_roll_joint: {armature: 0.0111, kp: 1332, kd: 4.25}    # leg, m g l 222, I 0.0115, carried 15.9, kd held from 291 (I free 0.0114), effort limit 35
  right_hip_pitch_joint: {armature: 0.0111, kp: 914, kd: 21.4}    # leg, m g l 46.9, I 0.926, carried 1.12, kd held from 86.6 (I free 0.056), effort limit 88
  right_hip_roll_joint: {armature: 0.0111, kp: 774.4, kd: 49.2}    # leg, m g l 56.8, I 0.785, carried 1.46, kd held from 83.4 (I free 0.129), effort limit 139
  right_hip_yaw_joint: {armature: 0.0111, kp: 493.5, kd: 6.8}    # leg, m g l 82.2, I 0.0494, carried 0.362, kd held from 28.5 (I free 0.0179), effort limit 88
  right_knee_joint: {armature: 0.0111, kp: 768.4, kd: 16.3}    # leg, m g l 128, I 0.127, carried 5.67, kd held from 133 (I free 0.0426), effort limit 139
  right_ankle_pitch_joint: {armature: 0.0111, kp: 1299, kd: 4.95}    # leg, m g l 217, I 0.0139, carried 14.8, kd held from 277 (I free 0.0132), effort limit 35
  right_ankle_roll_joint: {armature: 0.0111, kp: 1332, kd: 4.25}    # leg, m g l 222, I 0.0115, carried 15.9, kd held from 291 (I free 0.0114), effort limit 35
  waist_yaw_joint: {armature: 0.0111, kp: 268.7, kd: 17.1}    # m g l 29.1, I 0.272, effort limit 88
  waist_roll_joint: {armature: 0.0111, kp: 689.1, kd: 43.9}    # m g l 22.9, I 0.698, effort limit 35
  waist_pitch_joint: {armature: 0.0111, kp: 613.1, kd: 17.3}    # m g l 22.9, I 0.621, kd held from 39 (I free 0.0453), effort limit 35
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
