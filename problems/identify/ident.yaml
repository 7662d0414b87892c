# What `simplan identify` fits to the sit-down logs (format: docs/formats.md, "Identification files").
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
# The logs come from the exact contact law. Fitted with it smoothed over 2 mm, the trunk mass came out
# 36% low and the knee offset with the wrong sign; over 0.5 mm every value within 4.5%; over 0.2 mm
# within 3.5% (problems/identify/README.md). The fit runs 0.5 mm, then 0.2 mm from there: how far
# the values move between the two is the contact law's part of their standard deviations. The kept
# fit is fitted again under the explicit PD, and the better servo law kept: a robot's servo may
# close its loop as simplan's implicit PD does or on the measured state, and the fit cannot know.
simulation: {dt: 0.001, contact_smoothing: [0.0005, 0.0002], anchor: drag, pd: [implicit, explicit]}
