#pragma once
// A synthetic experiment run in MuJoCo: the robot that "really" runs it is the Model with the hidden
// parameter values applied, rebuilt in MuJoCo (mujoco_robot.hpp), so that the log comes from an
// engine whose dynamics, collision and contact the fit does not share. MuJoCo takes what it has of
// the hidden values: masses, inertias and centres of mass, servo gains, friction, and the
// calibration (encoder offsets, sensor biases). Contact stiffness and damping have no counterpart
// there: MuJoCo's soft contact is its own.
#include <string>
#include <vector>

#include "simplan/identify.hpp"

namespace simplan {

// The names of the parameters of `set` that MuJoCo's robot cannot take (contact.*.kp, kd, kp_h, kd_h).
std::vector<std::string> parametersWithoutMujocoCounterpart(const ParameterSet& set);

// As recordExperiment, with the start settled and the experiment run in MuJoCo at spec.sim.dt in
// spec.environment; the sensors are read as simplan's are (identify.hpp, the measurement model), at
// the start of each sample period. spec.sim's contact options are simplan's and are not used.
// Throws Error when MuJoCo refuses the model or finds a bad number in its state.
ExperimentLog recordExperimentInMujoco(const Model& model, const ParameterSet& set, const VecX& x_true,
                                       const NoiseModel& noise, const RecordSpec& spec);

}  // namespace simplan
