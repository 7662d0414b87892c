# What `simplan identify` fits to the squat logs that MuJoCo recorded (run.sh --mujoco; format:
# docs/formats.md, "Identification files"). Initial values are the robot overlay's; bounds are
# generous.
#
# The experiment is the squat of squat_targets.csv, not the sit-down: on the sit-down, simplan at
# the hidden values themselves ends 0.35 rad (attitude RMS) from MuJoCo's motion, farther than a fit
# with wrong values gets, so no fit can recover them; on the squat, simplan at the hidden values
# reproduces MuJoCo's readings to the sensor noise (README, "MuJoCo plays the robot").
# Friction is fitted, though little slides in a squat: its std (mostly the contact law's part)
# says how little the logs tell of it.
# Contact stiffness and damping have no counterpart in MuJoCo; they are fitted so that simplan's
# contact comes as close to MuJoCo's as it can, and have no truth.
link_groups:
  trunk: [pelvis, chest]
joint_groups:
  legs: ["*_hip_?", "*_knee_p", "*_ankle_?"]
parameters:
  contact.default.kp: {lower: 5.0e3, upper: 2.0e5}
  contact.default.kd: {lower: 100, upper: 1.0e4}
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
# As ident.yaml: 0.5 mm, then 0.2 mm from there, and the kept one again from the other end; then
# the kept fit under the explicit PD as well (MuJoCo's servo closes its loop on the measured state,
# where simplan's implicit PD adds dt Kp of damping), and the better servo law kept.
simulation: {dt: 0.001, contact_smoothing: [0.0005, 0.0002], anchor: drag, pd: [implicit, explicit]}
