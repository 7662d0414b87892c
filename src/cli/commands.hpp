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

}  // namespace simplan::cli
