# What the loop fits to logs that MuJoCo recorded (run.sh --mujoco; format: docs/formats.md,
# "Identification files"). As ident.yaml but for the contact law's schedule: MuJoCo's soft contact is
# closer to simplan's law smoothed over 2 mm than to the exact one (docs/identification.md), and
# contact kp and kd have no counterpart in MuJoCo: fitted, they are what makes simplan's contact
# move like MuJoCo's.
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
  max_iterations: 30
  fd_step: 1.0e-3
  loss: none
# From smooth to sharp; the fit keeps the smoothing whose law explains the logs best, then the servo
# law that does (MuJoCo's servo closes its loop on the measured state, as the explicit PD does).
simulation: {dt: 0.001, contact_smoothing: [0.002, 0.0005, 0.0002], anchor: drag, pd: [implicit, explicit]}
