# What the loop fits to the experiment's logs (format: docs/formats.md, "Identification files").
# Initial values are humanoid32's own; bounds are generous. Not fitted: friction. Nothing slides
# while the robot stands, so the logs say nothing about it that the fit's contact law does not
# invent (README.md here, "What the loop cannot close").
link_groups:
  trunk: [pelvis, chest]
joint_groups:
  legs: ["*_hip_?", "*_knee_p", "*_ankle_?"]
parameters:
  contact.default.kp: {lower: 5.0e3, upper: 2.0e5}
  contact.default.kd: {lower: 100, upper: 1.0e4}
  mass_scale.trunk: {lower: 0.5, upper: 1.5}
  com_offset.trunk.x: {lower: -0.1, upper: 0.1}
  kp_scale.legs: {lower: 0.5, upper: 1.5}
  joint_offset.l_knee_p: {lower: -0.05, upper: 0.05}
  joint_offset.r_knee_p: {lower: -0.05, upper: 0.05}
signals:                      # 1/sigma of each reading (../identify/noise.yaml), forces a little looser
  q: {sigma: 0.001745}
  imu_attitude: {sigma: 0.01745}
  imu_gyro: {sigma: 0.01745}
  foot_force: {sigma: 20}
  foot_moment: {sigma: 2}
solver:
  max_iterations: 40
  fd_step: 1.0e-3
  loss: none
# The robot obeys the exact contact law: the fit runs it smoothed over 0.5 mm, then 0.2 mm from
# there (as ../identify/ident.yaml). A 2 mm start is no help on such logs: measured on this loop, its
# 30 iterations lowered the cost by 1%. MuJoCo's logs want it (ident_mujoco.yaml). The kept fit is
# fitted again under the explicit PD, and the servo law that explains the logs better is kept.
simulation: {dt: 0.001, contact_smoothing: [0.0005, 0.0002], anchor: drag, pd: [implicit, explicit]}
