#pragma once
// One function per subcommand. main.cpp alone parses the command line (CLI11 is slow to compile),
// then calls these with plain argument structs. Each returns the process exit code; user errors
// throw simplan::Error, which main turns into one line on stderr and exit code 2.
#include <string>
#include <vector>

#include "simplan/robot_loader.hpp"

namespace simplan::cli {

struct RobotArgs {
  std::string robot;
  std::vector<std::string> package_paths;  // NAME=DIR
  bool fixed_base = false;
  bool ignore_missing_meshes = false;
  LoadOptions options() const;
};

struct InfoArgs {
  RobotArgs robot;
  bool json = false;
};
int runInfo(const InfoArgs& args);

struct FdArgs {
  RobotArgs robot;
  std::string state_file;
};
int runFd(const FdArgs& args);

struct SimArgs {
  RobotArgs robot;
  std::string trajectory;  // empty: hold the initial posture
  std::string posture;     // overlay posture to start from (default "stand" when the overlay has one)
  std::string out;
  double duration = 1.0, dt = 1e-3;
  double drop = 0.0;   // start this high above the ground [m]
  double tilt = 0.0;   // initial root pitch [rad]
  int record_every = 1;
  bool anchor_drag = false;
};
int runSim(const SimArgs& args);

struct BenchSimArgs {
  RobotArgs robot;
  long steps = 10000;
  int repeats = 3;
  double tilt = 0.3;  // initial forward pitch of the root [rad]: enough to topple
  bool json = false;
  bool vs_mujoco = false;
};
int runBenchSim(const BenchSimArgs& args);

struct BenchAccuracyArgs {
  RobotArgs robot{"humanoid32", {}, false, false};
  double duration = 0;  // simulated time of each scenario [s]; 0: 2 s knee contact, 1 s flight
  bool json = false;
};
int runBenchAccuracy(const BenchAccuracyArgs& args);

}  // namespace simplan::cli
