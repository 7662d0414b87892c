# What `simplan identify` fits to the sit-down logs that MuJoCo recorded (run.sh --mujoco); as ident.yaml
# but for the contact law (format: docs/formats.md, "Identification files").
# Initial values are the robot overlay's; bounds are generous.
link_groups:
  trunk: [pelvis, chest]
joint_groups:
  legs: ["*_hip_?", "*_knee_p", "*_ankle_?"]
parameters:
  contact.default.kp: {lower: 5.0e3, upper: 8.0e4}
  contact.default.kd: {lower: 100, upper: 5000}
  contact.default.mu: {lower: 0.2, upper: 1.5}
  mass_scale.trunk: {lower: 0.5, upper: 1.5}
  kp_scale.legs: {lower: 0.5, upper: 1.5}
  joint_offset.l_knee_p: {lower: -0.05, upper: 0.05}
signals:                      # 1/sigma of each reading (noise.yaml), forces a little looser
  q: {sigma: 0.001745}
  imu_attitude: {sigma: 0.01745}
  imu_gyro: {sigma: 0.01745}
  foot_force: {sigma: 20}
  foot_moment: {sigma: 2}
solver:
  max_iterations: 50
  fd_step: 1.0e-3            # of each range: smaller steps see the contact law's roughness
  loss: none
# MuJoCo's soft contact has no counterpart in simplan: each smoothing is fitted in turn, from the last
# result, and the one whose law explains the logs best is kept (on these logs 2 mm, docs/identification.md).
simulation: {dt: 0.001, contact_smoothing: [0.002, 0.0005, 0.0002], anchor: drag}
