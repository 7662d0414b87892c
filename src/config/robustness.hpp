#pragma once
// The `robustness:` section of a problem file (docs/problems.md).
#include "config/yaml_reader.hpp"
#include "simplan/robustness.hpp"

namespace simplan::config {

void readRobustness(const YamlReader& r, const YAML::Node& node, const Model& m, RobustnessSettings& out);

}  // namespace simplan::config
