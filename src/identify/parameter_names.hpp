#pragma once
// The identification's parameter vocabulary as YAML readers share it: ident.yaml and true_params.yaml
// (src/identify/parameters.cpp), and a problem's robustness section (src/config/robustness.cpp), so
// that one name means one model quantity everywhere.
#include <string>

#include "config/yaml_reader.hpp"
#include "simplan/identify.hpp"

namespace simplan {

// `link_groups` and `joint_groups` of `root` into set; messages name keys as prefix + "link_groups...".
void readParameterGroups(const config::YamlReader& r, const YAML::Node& root, const Model& m, ParameterSet& set,
                         const std::string& prefix);
// A parameter name (docs/formats.md lists the forms) resolved against the model and set's groups;
// errors name `key`. The definition's initial value is the model's current one.
ParameterDef parseParameterName(const config::YamlReader& r, const YAML::Node& at, const std::string& name,
                                const Model& m, const ParameterSet& set, const std::string& key);

}  // namespace simplan
