# h1_description: robot overlay written by `simplan init-robot` on 2026-12-22 (format: docs/robot-overlay.md).
# Every value is a guess, and the comment beside it says what it was based on. Check them.
# Checked: holding `stand` on flat ground, over 5 s of PD hold the centre of mass sank to 99.7% of its start height and the root tilted at most 0.06 rad; at the end the root still moved at 0.041 m/s (swaying, not at rest).
# Tuned by hand after init-robot: H1's collision model is one cylinder in the middle of each thigh
# and shin, ending 0.1 m short of the knee on either side, so a kneeling H1 had nothing to rest its
# knees on. `geometry.add` puts a sphere at each knee joint (a guess at the knee housing's size:
# check it against your robot). Then a `kneel` posture, found by settling a grid of 96 hip, knee and
# ankle pitch angles and keeping the one that rests upright from placements pitched by -0.1 to 0.1
# rad (docs/new-robot.md). And 16 times init-robot's kd on the hip, knee and ankle pitch joints:
# init-robot damps each joint's own subtree, but a standing leg carries the body, and under its kd
# H1's stand still swayed at 0.041 m/s after 5 s; with these it is at rest (0.004 m/s) after 2 s.
# With them the kneel rests from placements pitched -0.05 to 0.1 rad; at -0.1 it falls forward.
urdf: ../../../../shared/robots/unitree_h1/robots/h1_description/urdf/h1.urdf

geometry:
  add:
    - {link: left_knee_link, sphere: 0.06, position: [0.02, 0, 0]}
    - {link: right_knee_link, sphere: 0.06, position: [0.02, 0, 0]}

# kp = max(6 m g l, I (2 pi 5 Hz)^2), kd = 2 sqrt(kp I) (critically damped):
# m g l is the gravity torque per radian the joint meets standing (a leg joint carries the robot
# above it, any other joint its own subtree), I its joint-space inertia at the zero posture.
# armature: URDF has no field for it; 0.01 kg m^2 per 30 kg of robot stands in for a servo's
# reflected rotor inertia (a 1e-5 kg m^2 rotor geared 30:1) and keeps light links (hands) stable
# against contact sized for the robot's weight. Put your servos' own values.
joints:
  left_hip_yaw_joint: {armature: 0.0198, kp: 650.9, kd: 20.3}    # leg, m g l 108, I 0.159, effort limit 200
  left_hip_roll_joint: {armature: 0.0198, kp: 1586, kd: 101}    # leg, m g l 111, I 1.61, effort limit 200
  left_hip_pitch_joint: {armature: 0.0198, kp: 1507, kd: 1534}    # leg, m g l 136, I 1.53, effort limit 200
  left_knee_joint: {armature: 0.0198, kp: 1921, kd: 699}    # leg, m g l 320, I 0.249, effort limit 300
  left_ankle_joint: {armature: 0.0198, kp: 3207, kd: 290}    # leg, m g l 534, I 0.0256, effort limit 40
  right_hip_yaw_joint: {armature: 0.0198, kp: 652.3, kd: 20.3}    # leg, m g l 109, I 0.159, effort limit 200
  right_hip_roll_joint: {armature: 0.0198, kp: 1586, kd: 101}    # leg, m g l 111, I 1.61, effort limit 200
  right_hip_pitch_joint: {armature: 0.0198, kp: 1507, kd: 1534}    # leg, m g l 136, I 1.53, effort limit 200
  right_knee_joint: {armature: 0.0198, kp: 1923, kd: 699}    # leg, m g l 320, I 0.249, effort limit 300
  right_ankle_joint: {armature: 0.0198, kp: 3208, kd: 290}    # leg, m g l 535, I 0.0256, effort limit 40
  torso_joint: {armature: 0.0198, kp: 537.2, kd: 34.2}    # m g l 55.2, I 0.544, effort limit 200
  left_shoulder_pitch_joint: {armature: 0.0198, kp: 214.7, kd: 13.7}    # m g l 6.06, I 0.218, effort limit 40
  left_shoulder_roll_joint: {armature: 0.0198, kp: 196.6, kd: 12.5}    # m g l 6.02, I 0.199, effort limit 40
  left_shoulder_yaw_joint: {armature: 0.0198, kp: 50.99, kd: 3.25}    # m g l 3.28, I 0.0517, effort limit 18
  left_elbow_joint: {armature: 0.0198, kp: 45.62, kd: 2.9}    # m g l 1.21, I 0.0462, effort limit 18
  right_shoulder_pitch_joint: {armature: 0.0198, kp: 214.7, kd: 13.7}    # m g l 6.06, I 0.218, effort limit 40
  right_shoulder_roll_joint: {armature: 0.0198, kp: 196.6, kd: 12.5}    # m g l 6.02, I 0.199, effort limit 40
  right_shoulder_yaw_joint: {armature: 0.0198, kp: 50.99, kd: 3.25}    # m g l 3.28, I 0.0517, effort limit 18
  right_elbow_joint: {armature: 0.0198, kp: 45.62, kd: 2.9}    # m g l 1.21, I 0.0462, effort limit 18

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
