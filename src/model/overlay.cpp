#include "model/overlay.hpp"

#include <fnmatch.h>

#include <cmath>

#include "config/environment.hpp"
#include "config/yaml_reader.hpp"

namespace simplan {

bool globMatch(const std::string& pattern, const std::string& name) {
  return fnmatch(pattern.c_str(), name.c_str(), 0) == 0;
}

ContactParams OverlayContact::applyTo(ContactParams base) const {
  if (kp) base.kp = *kp;
  if (kd) base.kd = *kd;
  if (kp_h) base.kp_h = *kp_h;
  if (kd_h) base.kd_h = *kd_h;
  if (mu) base.mu = *mu;
  return base;
}

namespace {

using config::YamlReader;

double nonNegative(const YamlReader& r, const YAML::Node& n, const std::string& key) {
  const double v = r.toDouble(n, key);
  if (v < 0) r.fail(n, key, "must not be negative");
  return v;
}

void readContact(const YamlReader& r, const YAML::Node& n, const std::string& ctx, OverlayContact& c,
                 bool allow_links) {
  if (allow_links)
    r.checkKeys(n, ctx, {"links", "kp", "kd", "kp_h", "kd_h", "mu"});
  else
    r.checkKeys(n, ctx, {"kp", "kd", "kp_h", "kd_h", "mu"});
  if (n["kp"]) c.kp = nonNegative(r, n["kp"], ctx + ".kp");
  if (n["kd"]) c.kd = nonNegative(r, n["kd"], ctx + ".kd");
  if (n["kp_h"]) c.kp_h = nonNegative(r, n["kp_h"], ctx + ".kp_h");
  if (n["kd_h"]) c.kd_h = nonNegative(r, n["kd_h"], ctx + ".kd_h");
  if (n["mu"]) c.mu = nonNegative(r, n["mu"], ctx + ".mu");
}

}  // namespace

Overlay readOverlay(const std::string& path) {
  const YamlReader r(path);
  const YAML::Node& root = r.root();
  r.checkKeys(root, "", {"urdf", "fixed_base", "package_paths", "geometry", "joints", "mirror", "feet",
                         "contact", "postures", "collision", "inertial", "fitted"});
  Overlay o;
  o.path = path;
  if (!root["urdf"]) r.fail(root, "urdf", "missing: the overlay must name its URDF");
  o.urdf = r.toPath(root["urdf"], "urdf");
  if (root["fixed_base"]) o.fixed_base = r.toBool(root["fixed_base"], "fixed_base");

  if (const auto pp = root["package_paths"]) {
    r.requireMap(pp, "package_paths");
    for (const auto& kv : pp) {
      const std::string name = kv.first.as<std::string>();
      o.package_paths[name] = r.toPath(kv.second, "package_paths." + name);
    }
  }

  if (const auto g = root["geometry"]) {
    r.checkKeys(g, "geometry", {"spacing", "link_spacing", "max_vertices", "link_max_vertices", "add"});
    if (g["spacing"]) {
      o.spacing = r.toDouble(g["spacing"], "geometry.spacing");
      if (*o.spacing <= 0) r.fail(g["spacing"], "geometry.spacing", "must be positive");
    }
    if (const auto ls = g["link_spacing"]) {
      r.requireMap(ls, "geometry.link_spacing");
      for (const auto& kv : ls) {
        const std::string pat = kv.first.as<std::string>();
        const std::string key = "geometry.link_spacing." + pat;
        const double v = r.toDouble(kv.second, key);
        if (v <= 0) r.fail(kv.second, key, "must be positive");
        o.link_spacing.push_back({pat, v, YamlReader::line(kv.first)});
      }
    }
    if (g["max_vertices"]) {
      o.max_vertices = r.toInt(g["max_vertices"], "geometry.max_vertices");
      if (*o.max_vertices < 1) r.fail(g["max_vertices"], "geometry.max_vertices", "must be at least 1");
    }
    if (const auto add = g["add"]) {
      if (!add.IsSequence()) r.fail(add, "geometry.add", "expected a list of {link, sphere | box | cylinder, position, rotation}");
      for (size_t i = 0; i < add.size(); ++i) {
        const YAML::Node& a = add[i];
        const std::string key = "geometry.add[" + std::to_string(i) + "]";
        r.requireMap(a, key);
        r.checkKeys(a, key, {"link", "sphere", "box", "cylinder", "position", "rotation"});
        OverlayShape sh;
        sh.line = YamlReader::line(a);
        if (!a["link"]) r.fail(a, key + ".link", "missing: the link that carries the shape");
        sh.link = r.toString(a["link"], key + ".link");
        const int kinds = (a["sphere"] ? 1 : 0) + (a["box"] ? 1 : 0) + (a["cylinder"] ? 1 : 0);
        if (kinds != 1) r.fail(a, key, "give exactly one of sphere: RADIUS, box: [X, Y, Z], cylinder: [RADIUS, LENGTH]");
        const auto positive = [&](const YAML::Node& n, const std::string& k) {
          const double v = r.toDouble(n, k);
          if (!(v > 0)) r.fail(n, k, "must be positive");
          return v;
        };
        const auto list = [&](const YAML::Node& n, const std::string& k, size_t count) {
          if (!n.IsSequence() || n.size() != count) r.fail(n, k, "expected " + std::to_string(count) + " numbers");
          Vec3 v = Vec3::Zero();
          for (size_t c = 0; c < count; ++c) v[static_cast<int>(c)] = positive(n[c], k);
          return v;
        };
        if (a["sphere"]) {
          sh.kind = OverlayShape::Kind::Sphere;
          sh.size.x() = positive(a["sphere"], key + ".sphere");
        } else if (a["box"]) {
          sh.kind = OverlayShape::Kind::Box;
          sh.size = list(a["box"], key + ".box", 3);
        } else {
          sh.kind = OverlayShape::Kind::Cylinder;
          sh.size = list(a["cylinder"], key + ".cylinder", 2);
        }
        if (a["position"]) sh.origin.p = config::toVec3(r, a["position"], key + ".position");
        if (a["rotation"]) sh.origin.R = rotationFromVector(config::toVec3(r, a["rotation"], key + ".rotation"));
        o.added_shapes.push_back(sh);
      }
    }
    if (const auto lm = g["link_max_vertices"]) {
      r.requireMap(lm, "geometry.link_max_vertices");
      for (const auto& kv : lm) {
        const std::string pat = kv.first.as<std::string>();
        const std::string key = "geometry.link_max_vertices." + pat;
        const int v = r.toInt(kv.second, key);
        if (v < 1) r.fail(kv.second, key, "must be at least 1");
        o.link_max_vertices.push_back({pat, static_cast<double>(v), YamlReader::line(kv.first)});
      }
    }
  }

  if (const auto j = root["joints"]) {
    r.requireMap(j, "joints");
    for (const auto& kv : j) {
      OverlayJointRule rule;
      rule.pattern = kv.first.as<std::string>();
      rule.line = YamlReader::line(kv.first);
      const std::string ctx = "joints." + rule.pattern;
      r.checkKeys(kv.second, ctx, {"armature", "damping", "kp", "kd", "limit_kp", "limit_kd", "encoder_offset"});
      if (kv.second["armature"]) rule.armature = nonNegative(r, kv.second["armature"], ctx + ".armature");
      if (kv.second["damping"]) rule.damping = nonNegative(r, kv.second["damping"], ctx + ".damping");
      if (kv.second["kp"]) rule.kp = nonNegative(r, kv.second["kp"], ctx + ".kp");
      if (kv.second["kd"]) rule.kd = nonNegative(r, kv.second["kd"], ctx + ".kd");
      if (kv.second["limit_kp"]) rule.limit_kp = nonNegative(r, kv.second["limit_kp"], ctx + ".limit_kp");
      if (kv.second["limit_kd"]) rule.limit_kd = nonNegative(r, kv.second["limit_kd"], ctx + ".limit_kd");
      if (kv.second["encoder_offset"]) {
        rule.encoder_offset = r.toDouble(kv.second["encoder_offset"], ctx + ".encoder_offset");
        if (!(std::abs(*rule.encoder_offset) <= 0.5))
          r.fail(kv.second["encoder_offset"], ctx + ".encoder_offset", "must be within +-0.5 (rad or m)");
      }
      o.joint_rules.push_back(rule);
    }
  }

  if (const auto m = root["mirror"]) {
    if (!m.IsSequence()) r.fail(m, "mirror", "expected a list of [left, right] or [left, right, sign]");
    for (const auto& item : m) {
      if (!item.IsSequence() || item.size() < 2 || item.size() > 3)
        r.fail(item, "mirror", "expected [left, right] or [left, right, sign]");
      OverlayMirrorPair p;
      p.left = r.toString(item[0], "mirror");
      p.right = r.toString(item[1], "mirror");
      p.line = YamlReader::line(item);
      if (item.size() == 3) {
        p.sign = r.toDouble(item[2], "mirror");
        if (*p.sign != 1.0 && *p.sign != -1.0) r.fail(item[2], "mirror", "sign must be 1 or -1");
      }
      o.mirror.push_back(p);
    }
  }

  if (const auto f = root["feet"]) {
    r.checkKeys(f, "feet", {"left", "right"});
    o.feet_line = YamlReader::line(f);
    if (!f["left"] || !f["right"]) r.fail(f, "feet", "needs both left and right");
    o.left_foot = r.toString(f["left"], "feet.left");
    o.right_foot = r.toString(f["right"], "feet.right");
  }

  if (const auto c = root["contact"]) {
    r.checkKeys(c, "contact", {"law", "default", "groups"});
    if (c["law"]) {
      const std::string law = r.toString(c["law"], "contact.law");
      if (law == "vertex") o.contact_law = ContactLaw::Vertex;
      else if (law == "patch") o.contact_law = ContactLaw::Patch;
      else r.fail(c["law"], "contact.law", "unknown law '" + law + "' (known: vertex, patch)");
    }
    if (c["default"]) readContact(r, c["default"], "contact.default", o.contact_default, false);
    if (const auto g = c["groups"]) {
      r.requireMap(g, "contact.groups");
      for (const auto& kv : g) {
        OverlayContactGroup grp;
        grp.name = kv.first.as<std::string>();
        grp.line = YamlReader::line(kv.first);
        const std::string ctx = "contact.groups." + grp.name;
        if (grp.name == "default") r.fail(kv.first, ctx, "'default' is reserved; use contact.default");
        readContact(r, kv.second, ctx, grp.params, true);
        if (!kv.second["links"]) r.fail(kv.second, ctx + ".links", "missing: which links form the group");
        grp.link_patterns = r.toStringList(kv.second["links"], ctx + ".links");
        o.contact_groups.push_back(grp);
      }
    }
  }

  if (const auto p = root["postures"]) {
    r.requireMap(p, "postures");
    for (const auto& kv : p) {
      OverlayPosture post;
      post.name = kv.first.as<std::string>();
      post.line = YamlReader::line(kv.first);
      const std::string ctx = "postures." + post.name;
      if (kv.second.IsNull()) {
        o.postures.push_back(post);
        continue;
      }
      r.requireMap(kv.second, ctx);
      for (const auto& jv : kv.second) {
        const std::string joint = jv.first.as<std::string>();
        post.values.emplace_back(joint, r.toDouble(jv.second, ctx + "." + joint));
        post.lines.push_back(YamlReader::line(jv.first));
      }
      o.postures.push_back(post);
    }
  }
  if (const auto c = root["collision"]) {
    r.checkKeys(c, "collision", {"environment_links", "self_ignore"});
    if (const auto e = c["environment_links"]) {
      o.env_collision_links = r.toStringList(e, "collision.environment_links");
      o.env_collision_line = YamlReader::line(e);
    }
    if (const auto si = c["self_ignore"]) {
      if (!si.IsSequence()) r.fail(si, "collision.self_ignore", "expected a list of [link, link] pairs");
      for (const auto& item : si) {
        if (!item.IsSequence() || item.size() != 2) r.fail(item, "collision.self_ignore", "expected [link, link]");
        o.self_ignore.emplace_back(r.toString(item[0], "collision.self_ignore"),
                                   r.toString(item[1], "collision.self_ignore"));
        o.self_ignore_lines.push_back(YamlReader::line(item));
      }
    }
  }
  if (const auto in = root["inertial"]) {
    r.requireMap(in, "inertial");
    for (const auto& kv : in) {
      OverlayInertial rule;
      rule.pattern = kv.first.as<std::string>();
      rule.line = YamlReader::line(kv.first);
      const std::string ctx = "inertial." + rule.pattern;
      r.checkKeys(kv.second, ctx, {"mass_scale", "com_offset"});
      if (kv.second["mass_scale"]) {
        rule.mass_scale = r.toDouble(kv.second["mass_scale"], ctx + ".mass_scale");
        if (!(rule.mass_scale > 0)) r.fail(kv.second["mass_scale"], ctx + ".mass_scale", "must be positive");
      }
      if (const auto c = kv.second["com_offset"]) {
        if (!c.IsSequence() || c.size() != 3) r.fail(c, ctx + ".com_offset", "expected [x, y, z]");
        for (int k = 0; k < 3; ++k) rule.com_offset[k] = r.toDouble(c[k], ctx + ".com_offset");
      }
      o.inertial.push_back(rule);
    }
  }
  if (const auto f = root["fitted"]) {
    r.requireMap(f, "fitted");
    for (const auto& kv : f) {
      const std::string name = kv.first.as<std::string>();
      o.fitted.emplace_back(name, r.toDouble(kv.second, "fitted." + name));
    }
  }
  return o;
}

}  // namespace simplan
