#pragma once
// Strict reading of YAML config files: every error names the file, the line and the key, and a key
// the reader was not told about is an error (a typo must never become a silent default).
#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "simplan/error.hpp"

namespace simplan::config {

class YamlReader {
 public:
  // Parses `path`; a missing file or a YAML syntax error throws Error with file and line.
  explicit YamlReader(std::string path);

  const std::string& path() const { return path_; }
  const YAML::Node& root() const { return root_; }

  static int line(const YAML::Node& node) { return node.Mark().line >= 0 ? node.Mark().line + 1 : 0; }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& msg) const;

  // `node` must be a map (whose keys are all names: then kv.first.as<std::string>() cannot throw);
  // checkKeys also wants every key in `allowed`. `context` names it in messages ("joints").
  void requireMap(const YAML::Node& node, const std::string& context) const;
  void checkKeys(const YAML::Node& node, const std::string& context,
                 std::initializer_list<const char*> allowed) const;

  double toDouble(const YAML::Node& node, const std::string& key) const;
  bool toBool(const YAML::Node& node, const std::string& key) const;
  int toInt(const YAML::Node& node, const std::string& key) const;
  std::string toString(const YAML::Node& node, const std::string& key) const;
  std::vector<std::string> toStringList(const YAML::Node& node, const std::string& key) const;

  // A path in the file, taken relative to the file's folder unless absolute.
  std::string toPath(const YAML::Node& node, const std::string& key) const;

 private:
  std::string path_;
  YAML::Node root_;
};

}  // namespace simplan::config
