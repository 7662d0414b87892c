# Unitree G1 kneels down from standing (the humanoid32 problem problems/sit_down.yaml on a public
# robot): both knees and the toes end on the ground, and nothing says in which order or whether the
# hands help. The robot's URDF comes from ../shared/robots; its overlay was written by `simplan
# init-robot` and given a kneeling posture (problems/robots/unitree_g1/unitree_g1.yaml). Format:
# docs/problems.md; the path from a URDF to this file: docs/new-robot.md.
robot: ../robots/unitree_g1/unitree_g1.yaml

start:
  posture: stand
  settle_time: 0.5

goal:
  posture: kneel
  # The kneeling toes under the middle of the standing soles (`simplan settle --goal-for stand`
  # prints the same numbers: the root ends 0.34 m ahead, at 0.487 m).
  root: {relative_to_start: {}}

search_space:
  control_postures: 3
  interpolation: lagrange
  joints: ["*"]
  symmetric: true
  duration: [1, 5]
  settle_time: 1.0

# The reference's Table III is sized for a 94 kg robot. G1 weighs 33 kg: a foot force above 3 and 6
# times its weight (1000, 2000 N), and a foot moment above its ankles' effort limit (35 N m; twice
# that is the hard limit). Its servos clamp at their effort limits (139 N m at the knees), so the
# torque limits only keep the reference's meaning of "soft": at the clamp, not below it.
objective:
  root_position: {soft: 0.1, hard: 1.0}
  root_rotation: {soft: 0.2, hard: 1.5708}
  foot_force: {soft: 1000, hard: 2000}
  foot_moment: {soft: 35, hard: 70}
  joint_torque: {soft: 140, hard: 280}
  stop_penalty: fraction

search:
  algorithm: paper-ea
  population: 256
  seed: 1
  budget_seconds: 300
  stagnation_generations: 0

# Everyday model error, as for humanoid32 (docs/robustness.md), on G1's own links and joints.
# Measured on seeds 1 to 3 (docs/new-robot.md), planning against it does worse here than planning on
# the nominal robot alone: `simplan plan THIS --nominal` keeps these ranges for the final check and
# reached the goal in MuJoCo and in 74 and 80% of fresh worlds on seeds 1 and 2, the robust plans none.
robustness:
  scenarios: 12
  aggregate: mean
  feasible_fraction: 1.0
  goal_margin: 0.7
  link_groups:
    trunk: [pelvis, torso_link]
  joint_groups:
    legs: ["*_hip_*", "*_knee_joint", "*_ankle_*"]
    upper: ["waist_*", "*_shoulder_*", "*_elbow_joint", "*_wrist_*"]
  perturb:
    contact.*.mu: {scale: [0.7, 1.3]}
    contact.*.kp: {scale: [0.5, 2.0], distribution: log_uniform}
    contact.*.kd: {scale: [0.5, 2.0], distribution: log_uniform}
    contact.*.kp_h: {scale: [0.5, 2.0], distribution: log_uniform}
    contact.*.kd_h: {scale: [0.5, 2.0], distribution: log_uniform}
    kp_scale.legs: {range: [0.85, 1.15]}
    kd_scale.legs: {range: [0.85, 1.15]}
    kp_scale.upper: {range: [0.85, 1.15]}
    kd_scale.upper: {range: [0.85, 1.15]}
    mass_scale.trunk: {range: [0.9, 1.1]}
    com_offset.trunk.x: {range: [-0.02, 0.02]}
    com_offset.trunk.y: {range: [-0.02, 0.02]}
    joint_offset.*: {range: [-0.003, 0.003]}
    start.pitch: {range: [-0.02, 0.02]}
    control.latency_steps: {range: [0, 1]}
    contact.vertex_jitter: {range: [0, 0.002]}
  drag_anchor_probability: 0.5
  carry_start_anchors_probability: 0.5
