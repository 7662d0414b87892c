#include "config/yaml_reader.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

namespace simplan::config {

YamlReader::YamlReader(std::string path) : path_(std::move(path)) {
  std::ifstream in(path_);
  if (!in) throw Error(path_, 0, "", "cannot open file");
  try {
    root_ = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw Error(path_, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "YAML syntax error: " + e.msg);
  }
  if (!root_.IsDefined() || root_.IsNull()) throw Error(path_, 0, "", "file is empty");
}

void YamlReader::fail(const YAML::Node& node, const std::string& key, const std::string& msg) const {
  throw Error(path_, line(node), key, msg);
}

void YamlReader::requireMap(const YAML::Node& node, const std::string& context) const {
  if (!node.IsMap()) fail(node, context, "expected a map of keys");
  // YAML allows a list or a map as a key ("{[0, 1]: x}", "? [a]"); a name is what every caller
  // reads a key as.
  for (const auto& kv : node)
    if (!kv.first.IsScalar()) fail(kv.first, context, "a key must be a name, not a list or a map");
}

void YamlReader::checkKeys(const YAML::Node& node, const std::string& context,
                           std::initializer_list<const char*> allowed) const {
  requireMap(node, context);
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      fail(kv.first, context.empty() ? k : context + "." + k, "unknown key (expected one of: " + list + ")");
    }
  }
}

double YamlReader::toDouble(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(node, key, "expected a number");
  double v;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(node, key, "expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail(node, key, "expected a finite number, got '" + node.Scalar() + "'");
  return v;
}

bool YamlReader::toBool(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(node, key, "expected true or false");
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    fail(node, key, "expected true or false, got '" + node.Scalar() + "'");
  }
}

int YamlReader::toInt(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(node, key, "expected an integer");
  try {
    return node.as<int>();
  } catch (const YAML::Exception&) {
    fail(node, key, "expected an integer, got '" + node.Scalar() + "'");
  }
}

std::string YamlReader::toString(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) fail(node, key, "expected a string");
  return node.Scalar();
}

std::vector<std::string> YamlReader::toStringList(const YAML::Node& node, const std::string& key) const {
  std::vector<std::string> out;
  if (node.IsScalar()) {
    out.push_back(node.Scalar());
    return out;
  }
  if (!node.IsSequence()) fail(node, key, "expected a list of strings");
  for (const auto& item : node) out.push_back(toString(item, key));
  return out;
}

std::string YamlReader::toPath(const YAML::Node& node, const std::string& key) const {
  std::filesystem::path p(toString(node, key));
  if (p.is_relative()) p = std::filesystem::path(path_).parent_path() / p;
  return p.lexically_normal().string();
}

}  // namespace simplan::config
