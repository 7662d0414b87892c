# Rotating on the knees (the reference's Sec. II-C-3): from kneeling to kneeling turned 0.5 rad
# clockwise (seen from above) about the vertical through the root. Not symmetric: the knees must
# roll, slide or step, and nothing says which. Format: docs/problems.md.
robot: robots/humanoid32/humanoid32.yaml

environment:
  planes: [{normal: [0, 0, 1], offset: 0}]

start:
  posture: kneel            # the overlay's named posture
  settle_time: 0.5

goal:
  posture: kneel
  # `simplan settle humanoid32 --posture kneel --yaw -0.5`
  root: {position: [0.003, 0.0, 0.524], rotation: [0.0006, 0.0049, -0.5]}

search_space:
  control_postures: 3       # q_0 = start, q_1 searched, q_2 = goal (the reference's M = 3)
  interpolation: lagrange
  joints: ["*"]             # every joint's q_1 within its range of motion
  symmetric: false          # turning is not left-right symmetric
  duration: [1, 5]          # t_m range [s]
  settle_time: 1.0          # the goal posture is held 1 s after t_m

# The reference's Tables II and III (the defaults), spelled out.
objective:
  w_t: 10
  w_e: 1
  W_t: 1.0e6
  W_r: 1.0e6
  W_f: 1.0e3
  W_e: 1.0e6
  W_c: 1.0e6
  root_position: {soft: 0.1, hard: 1.0}
  root_rotation: {soft: 0.2, hard: 1.5708}
  foot_force: {soft: 2000, hard: 4000}
  foot_moment: {soft: 50, hard: 100}
  joint_torque: {soft: 300, hard: 600}
  joint_velocity: {soft: 3.1416, hard: 6.2832}
  collision_hard: 100
  accumulation: worst
  # P_t as the fraction of the motion not run, not the reference's time not run: with the time, a
  # rollout that stops at a hard limit costs least when the motion is short, and before any rollout
  # survives the contact impacts the search converges on the most violent drops (docs/objective.md).
  stop_penalty: fraction

search:
  algorithm: paper-ea
  population: 256           # the reference used 1024 on 50 threads; on 2 cores 256 gives four times
                            # the generations in the same time (population: 1024 reproduces it)
  seed: 1
  budget_seconds: 240
  stagnation_generations: 0 # use the whole budget: paper-ea restarts when a run stalls

# Plan against everyday model error (docs/robustness.md): every gene is scored on the nominal robot
# and 11 copies perturbed within it, and is feasible only when it is feasible on all 12. `simplan
# robustness` (run at the end of `plan`) then checks the motion on 50 fresh copies and in MuJoCo.
# Without this section the search plans on the nominal robot alone.
robustness:
  scenarios: 12
  aggregate: mean
  feasible_fraction: 1.0
  goal_margin: 0.7          # plan to end within 70% of the goal's soft limits in every world
  link_groups:
    trunk: [pelvis, chest]
  joint_groups:
    legs: ["*_hip_?", "*_knee_p", "*_ankle_?"]
    upper: ["torso_*", "neck_*", "*_collar_y", "*_shoulder_?", "*_elbow_p", "*_wrist_?"]
  perturb:
    contact.*.mu: {scale: [0.7, 1.3]}                               # friction
    contact.*.kp: {scale: [0.5, 2.0], distribution: log_uniform}   # ground stiffness and damping
    contact.*.kd: {scale: [0.5, 2.0], distribution: log_uniform}
    contact.*.kp_h: {scale: [0.5, 2.0], distribution: log_uniform}
    contact.*.kd_h: {scale: [0.5, 2.0], distribution: log_uniform}
    kp_scale.legs: {range: [0.85, 1.15]}                           # servo gains
    kd_scale.legs: {range: [0.85, 1.15]}
    kp_scale.upper: {range: [0.85, 1.15]}
    kd_scale.upper: {range: [0.85, 1.15]}
    mass_scale.trunk: {range: [0.9, 1.1]}                          # trunk mass and centre of mass
    com_offset.trunk.x: {range: [-0.02, 0.02]}
    com_offset.trunk.y: {range: [-0.02, 0.02]}
    joint_offset.*: {range: [-0.003, 0.003]}                       # encoder calibration [rad]
    start.pitch: {range: [-0.02, 0.02]}                            # initial attitude [rad]
    control.latency_steps: {range: [0, 1]}
    contact.vertex_jitter: {range: [0, 0.002]}                     # contact geometry [m]
  drag_anchor_probability: 0.5
  carry_start_anchors_probability: 0.5
