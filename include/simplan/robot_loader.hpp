#pragma once
// Builds a Model from a URDF (urdfdom) and an optional robot overlay YAML.
#include <map>
#include <optional>
#include <string>

#include "simplan/model.hpp"

namespace simplan {

struct LoadOptions {
  // package://NAME/... resolves to DIR/... ; searched before ROS_PACKAGE_PATH (whose entries are
  // folders holding package folders named NAME).
  std::map<std::string, std::string> package_paths;
  // Fix the root to the world instead of giving it a 6-DoF free joint.
  std::optional<bool> fixed_base;
  // Treat a missing collision mesh as a warning (the link then has no vertices from it).
  bool ignore_missing_meshes = false;
  // Overrides the overlay's primitive sampling spacing [m].
  std::optional<double> vertex_spacing;
  // Read a URDF alone, even when an overlay named like it lies beside it (simplan init-robot).
  bool bare = false;
  // Overrides the overlay's geometry.max_vertices (every link; link_max_vertices still apply).
  std::optional<int> max_vertices;
};

// `spec` is one of:
//   - a URDF file (an overlay named like it with .yaml beside it is used when present),
//   - a robot overlay .yaml file naming its URDF,
//   - the name of a bundled robot (problems/robots/NAME/NAME.yaml).
// Throws simplan::Error with file, line and key on bad input.
Model loadRobot(const std::string& spec, const LoadOptions& options = {});

// Parses "NAME=DIR" (from --package-path) into options.package_paths; throws on a malformed entry.
void addPackagePath(LoadOptions& options, const std::string& name_equals_dir);

// Folder that holds the bundled robots.
std::string bundledRobotsDir();

}  // namespace simplan
