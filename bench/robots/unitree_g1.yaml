# Unitree G1 (29 DoF) from ../shared/robots, for `simplan bench vertices`: a robot whose collision
# geometry is meshes (27,956 hull vertices). Gains: Unitree's public RL controller (unitree_rl_gym,
# g1_config.py: kp 100 hips, 150 knees, 40 ankles) balances actively; under plain PD hold the leg's
# joints in series must be stiffer than gravity's toppling stiffness m g h (about 33 kg x 9.81 x 0.7 m
# = 230 N m/rad). With three times that controller's gains the series came to about 250, and G1 still
# leaned onto its toes and fell within 2 s; with these it stands.
# Armature: about the rotor inertias of Unitree's MuJoCo model of G1.
urdf: ../../../shared/robots/unitree_g1/robots/g1_description/g1_29dof_rev_1_0.urdf
fixed_base: false

joints:
  default: {armature: 0.01, damping: 0.1, kp: 40, kd: 1}
  "*_hip_*_joint": {armature: 0.025, kp: 800, kd: 16}
  "*_knee_joint": {armature: 0.025, kp: 1000, kd: 20}
  "*_ankle_*_joint": {armature: 0.01, kp: 600, kd: 12}
  "waist_*_joint": {armature: 0.025, kp: 600, kd: 12}
  "*_wrist_*_joint": {armature: 0.005, kp: 20, kd: 0.5}

feet: {left: left_ankle_roll_link, right: right_ankle_roll_link}

# Per vertex (the default law): a link's stiffness grows with the vertices that touch, so
# geometry.max_vertices changes it. unitree_g1_patch.yaml is this robot under the patch law.
contact:
  default: {kp: 2.0e4, kd: 5.0e2, kp_h: 2.0e4, kd_h: 5.0e2, mu: 0.8}

postures:
  stand:   # Unitree's default standing angles
    left_hip_pitch_joint: -0.1
    right_hip_pitch_joint: -0.1
    left_knee_joint: 0.3
    right_knee_joint: 0.3
    left_ankle_pitch_joint: -0.2
    right_ankle_pitch_joint: -0.2
