#pragma once
// YAML values that problem files and experiment logs share: vectors, rotation vectors and the
// environment section (planes and static boxes), read with file:line:key errors.
#include <string>

#include "config/yaml_reader.hpp"
#include "simplan/simulator.hpp"

namespace simplan::config {

Vec3 toVec3(const YamlReader& r, const YAML::Node& n, const std::string& key);
// Reads the section into env: its planes replace env's (none without a planes key), its boxes are added.
void readEnvironment(const YamlReader& r, const YAML::Node& n, Environment& env);

}  // namespace simplan::config
