#include "cli/commands.hpp"

namespace simplan::cli {

LoadOptions RobotArgs::options() const {
  LoadOptions o;
  for (const auto& p : package_paths) addPackagePath(o, p);
  if (fixed_base) o.fixed_base = true;
  o.ignore_missing_meshes = ignore_missing_meshes;
  return o;
}

}  // namespace simplan::cli
