# h1_description: robot overlay written by `simplan init-robot` on 2026-12-24 (format: docs/robot-overlay.md).
# Every value is a guess, and the comment beside it says what it was based on. Check them.
# Checked: holding `stand` on flat ground, over 5 s of PD hold the centre of mass sank to 99.7% of its start height and the root tilted at most 0.053 rad; at the end the root still moved at 0.02 m/s (swaying, not at rest).
# Servos: under explicit PD at 1 ms the gains' largest mode is 2 of the bound 4 (stable).
# Made with `simplan init-robot h1.urdf --armature 0.1`: MuJoCo Menagerie's H1 gives every joint
# 0.1 kg m^2 of armature, and init-robot's servo bound on kd grows with it (docs/new-robot.md).
# Tuned by hand after init-robot: H1's collision model is one cylinder in the middle of each thigh
# and shin, ending 0.1 m short of the knee on either side, so a kneeling H1 had nothing to rest its
# knees on. `geometry.add` puts a sphere at each knee joint (a guess at the knee housing's size:
# check it against your robot). Then a `kneel` posture, found by settling a grid of 96 hip, knee and
# ankle pitch angles and keeping the one that rests upright from placements pitched by -0.1 to 0.1
# rad (docs/new-robot.md).
urdf: ../../../../shared/robots/unitree_h1/robots/h1_description/urdf/h1.urdf

geometry:
  add:
    - {link: left_knee_link, sphere: 0.06, position: [0.02, 0, 0]}
    - {link: right_knee_link, sphere: 0.06, position: [0.02, 0, 0]}

# kp = max(6 m g l, I (2 pi 5 Hz)^2), kd = 2 sqrt(kp I) (critically damped):
# m g l is the gravity torque per radian the joint meets standing (a leg joint carries the robot
# above it, any other joint its own subtree), I its joint-space inertia at the zero posture;
# kd damps I and, on a leg, the inertia of the part it carries standing (m r^2, 'carried'),
# but is held where servos closing their loops every 1 ms stay stable with half a margin
# (the largest generalized eigenvalue of (dt^2 Kp + 2 dt Kd, M) at most 2; I free is the inertia
# a joint meets with every other joint and the root free; 'held from' gives the kd it wanted):
# MuJoCo's PD and a real servo are explicit at dt, and past the bound they chatter and fall.
# armature: URDF has no field for it; 0.1 kg m^2 (--armature) on every joint without one, the servos' reflected rotor inertia.
joints:
  left_hip_yaw_joint: {armature: 0.1, kp: 650.9, kd: 35}    # leg, m g l 108, I 0.239, carried 0.232, effort limit 200
  left_hip_roll_joint: {armature: 0.1, kp: 1665, kd: 184}    # leg, m g l 111, I 1.69, carried 3.42, effort limit 200
  left_hip_pitch_joint: {armature: 0.1, kp: 1586, kd: 167}    # leg, m g l 136, I 1.61, carried 2.8, effort limit 200
  left_knee_joint: {armature: 0.1, kp: 1921, kd: 131}    # leg, m g l 320, I 0.329, carried 18.3, kd held from 378 (I free 0.159), effort limit 300
  left_ankle_joint: {armature: 0.1, kp: 3207, kd: 85.6}    # leg, m g l 534, I 0.106, carried 48.9, kd held from 793 (I free 0.105), effort limit 40
  right_hip_yaw_joint: {armature: 0.1, kp: 652.3, kd: 35.7}    # leg, m g l 109, I 0.239, carried 0.249, effort limit 200
  right_hip_roll_joint: {armature: 0.1, kp: 1665, kd: 185}    # leg, m g l 111, I 1.69, carried 3.44, effort limit 200
  right_hip_pitch_joint: {armature: 0.1, kp: 1586, kd: 167}    # leg, m g l 136, I 1.61, carried 2.8, effort limit 200
  right_knee_joint: {armature: 0.1, kp: 1923, kd: 131}    # leg, m g l 320, I 0.329, carried 18.3, kd held from 378 (I free 0.159), effort limit 300
  right_ankle_joint: {armature: 0.1, kp: 3208, kd: 85.6}    # leg, m g l 535, I 0.106, carried 48.9, kd held from 793 (I free 0.105), effort limit 40
  torso_joint: {armature: 0.1, kp: 616.4, kd: 39.2}    # m g l 55.2, I 0.625, effort limit 200
  left_shoulder_pitch_joint: {armature: 0.1, kp: 293.9, kd: 18.7}    # m g l 6.06, I 0.298, effort limit 40
  left_shoulder_roll_joint: {armature: 0.1, kp: 275.8, kd: 17.6}    # m g l 6.02, I 0.279, effort limit 40
  left_shoulder_yaw_joint: {armature: 0.1, kp: 130.2, kd: 8.29}    # m g l 3.28, I 0.132, effort limit 18
  left_elbow_joint: {armature: 0.1, kp: 124.8, kd: 7.94}    # m g l 1.21, I 0.126, effort limit 18
  right_shoulder_pitch_joint: {armature: 0.1, kp: 293.9, kd: 18.7}    # m g l 6.06, I 0.298, effort limit 40
  right_shoulder_roll_joint: {armature: 0.1, kp: 275.8, kd: 17.6}    # m g l 6.02, I 0.279, effort limit 40
  right_shoulder_yaw_joint: {armature: 0.1, kp: 130.2, kd: 8.29}    # m g l 3.28, I 0.132, effort limit 18
  right_elbow_joint: {armature: 0.1, kp: 124.8, kd: 7.94}    # m g l 1.21, I 0.126, effort limit 18

# left/right pairs from the names (l/r, left/right, L/R); signs follow from the axes
mirror:
  - [left_hip_yaw_joint, right_hip_yaw_joint]
  - [left_hip_roll_joint, right_hip_roll_joint]
  - [left_hip_pitch_joint, right_hip_pitch_joint]
  - [left_knee_joint, right_knee_joint]
  - [left_ankle_joint, right_ankle_joint]
  - [left_shoulder_pitch_joint, right_shoulder_pitch_joint]
  - [left_shoulder_roll_joint, right_shoulder_roll_joint]
  - [left_shoulder_yaw_joint, right_shoulder_yaw_joint]
  - [left_elbow_joint, right_elbow_joint]

feet: {left: left_ankle_link, right: right_ankle_link}    # the lowest links at the zero posture (within 10 mm of the lowest vertex), one on each side

# per link (law: patch): standing, each foot carries half of 59.3 kg and sinks 2 mm;
# kd critically damps that. mu: a rubber sole on a hard floor.
contact:
  law: patch
  default: {kp: 1.46e+05, kd: 4.16e+03, kp_h: 1.46e+05, kd_h: 4.16e+03, mu: 0.8}

# collision: environment_links default to every link off the legs (the chains root -> feet)

postures:
  stand: {}    # the zero posture, checked: it stands
  kneel:       # on both knees and the toes (root pitch -0.02 rad at rest)
    left_hip_pitch_joint: -0.2
    right_hip_pitch_joint: -0.2
    left_knee_joint: 2.05            # the knee's limit
    right_knee_joint: 2.05
    left_ankle_joint: -0.2
    right_ankle_joint: -0.2
