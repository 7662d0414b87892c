# The "real" robot of the sim-to-real loop (README.md here): humanoid32 as it might come out of the
# workshop, wrong in ways beyond the bundled problems' everyday model error (their robustness
# ranges, in brackets). `simplan apply-params humanoid32 --params hidden_robot.yaml` makes it an
# overlay; `simplan record --true-params hidden_robot.yaml` runs an experiment on it. The loop never
# reads these values: it only sees what the robot does. Format: docs/formats.md, "Identification files".
link_groups:
  trunk: [pelvis, chest]
joint_groups:
  legs: ["*_hip_?", "*_knee_p", "*_ankle_?"]
parameters:
  contact.default.kp: 8.0e3      # a ground 2.5 times softer under all but the knee pads (x0.5 to x2)
  contact.default.kd: 400        # (x0.5 to x2)
  contact.default.mu: 0.5        # foot friction x0.63 (x0.7 to x1.3)
  mass_scale.trunk: 1.2          # a battery pack: trunk +20% (x0.9 to x1.1) ...
  com_offset.trunk.x: 0.035      # ... mounted 3.5 cm forward (+-2 cm)
  kp_scale.legs: 0.75            # leg servos 25% softer (x0.85 to x1.15)
  joint_offset.l_knee_p: 0.02    # knee encoders off by 20 and -10 mrad (+-3 mrad)
  joint_offset.r_knee_p: -0.01
