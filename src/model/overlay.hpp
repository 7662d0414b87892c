#pragma once
// The robot overlay as written in its YAML file, before it is matched against a URDF. Entries keep
// their line so that a name that matches nothing can be reported where it was written.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "simplan/model.hpp"

namespace simplan {

struct OverlayJointRule {
  std::string pattern;  // "default" or a joint-name glob
  int line = 0;
  std::optional<double> armature, damping, kp, kd, limit_kp, limit_kd, encoder_offset;
};

struct OverlayMirrorPair {
  std::string left, right;
  std::optional<double> sign;
  int line = 0;
};

struct OverlayContact {
  std::optional<double> kp, kd, kp_h, kd_h, mu;
  ContactParams applyTo(ContactParams base) const;
};

struct OverlayContactGroup {
  std::string name;
  std::vector<std::string> link_patterns;
  OverlayContact params;
  int line = 0;
};

struct OverlayPosture {
  std::string name;
  std::vector<std::pair<std::string, double>> values;
  std::vector<int> lines;
  int line = 0;
};

struct OverlayPattern {
  std::string pattern;
  double value = 0;
  int line = 0;
};

// Cumulative changes of a body's inertial (fitted models, `simplan identify --robot-out`).
struct OverlayInertial {
  std::string pattern;  // glob over the links that carry a body
  int line = 0;
  double mass_scale = 1;  // mass and rotational inertia
  Vec3 com_offset = Vec3::Zero();  // body frame [m]
};

// A collision primitive the URDF lacks (geometry.add): sampled into contact vertices like the URDF's
// own, for example a knee the URDF's simplified collision model leaves bare.
struct OverlayShape {
  enum class Kind { Sphere, Box, Cylinder };
  std::string link;
  Kind kind = Kind::Sphere;
  Vec3 size = Vec3::Zero();  // sphere: (radius, -, -); box: edges; cylinder: (radius, length, -), axis z
  Pose origin;               // in the link's frame
  int line = 0;
};

struct Overlay {
  std::string path;
  std::string urdf;  // resolved against the overlay's folder
  std::optional<bool> fixed_base;
  std::map<std::string, std::string> package_paths;
  std::optional<double> spacing;
  std::vector<OverlayPattern> link_spacing;
  std::optional<int> max_vertices;
  std::vector<OverlayPattern> link_max_vertices;  // value: a whole number >= 1
  std::vector<OverlayShape> added_shapes;
  std::vector<OverlayJointRule> joint_rules;
  std::vector<OverlayMirrorPair> mirror;
  std::string left_foot, right_foot;
  int feet_line = 0;
  OverlayContact contact_default;
  std::optional<ContactLaw> contact_law;
  std::vector<OverlayContactGroup> contact_groups;
  std::vector<OverlayPosture> postures;
  std::vector<std::string> env_collision_links;  // patterns
  int env_collision_line = 0;
  std::vector<std::pair<std::string, std::string>> self_ignore;
  std::vector<int> self_ignore_lines;
  std::vector<OverlayInertial> inertial;
  std::vector<std::pair<std::string, double>> fitted;  // Model::fitted_parameters
};

// Throws Error(file, line, key, ...) on a syntax error, unknown key or wrong type.
Overlay readOverlay(const std::string& path);

// Shell-glob match of a whole name.
bool globMatch(const std::string& pattern, const std::string& name);

}  // namespace simplan
