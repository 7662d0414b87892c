#include "config/environment.hpp"

#include <cmath>

namespace simplan::config {

Vec3 toVec3(const YamlReader& r, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 3) r.fail(n, key, "expected [x, y, z]");
  return Vec3(r.toDouble(n[0], key), r.toDouble(n[1], key), r.toDouble(n[2], key));
}

void readEnvironment(const YamlReader& r, const YAML::Node& n, Environment& env) {
  r.checkKeys(n, "environment", {"planes", "boxes"});
  env.planes.clear();
  if (const auto ps = n["planes"]) {
    if (!ps.IsSequence()) r.fail(ps, "environment.planes", "expected a list of {normal, offset}");
    for (const auto& p : ps) {
      r.checkKeys(p, "environment.planes", {"normal", "offset"});
      Plane plane;
      if (p["normal"]) {
        const Vec3 nrm = toVec3(r, p["normal"], "environment.planes.normal");
        if (nrm.norm() < 1e-9) r.fail(p["normal"], "environment.planes.normal", "must not be zero");
        plane.normal = nrm.normalized();
      }
      if (p["offset"]) plane.offset = r.toDouble(p["offset"], "environment.planes.offset");
      env.planes.push_back(plane);
    }
  }
  if (const auto bs = n["boxes"]) {
    if (!bs.IsSequence()) r.fail(bs, "environment.boxes", "expected a list of {center, size, rotation}");
    for (const auto& b : bs) {
      r.checkKeys(b, "environment.boxes", {"center", "size", "rotation"});
      if (!b["center"] || !b["size"]) r.fail(b, "environment.boxes", "needs center and size");
      StaticBox box;
      box.pose.p = toVec3(r, b["center"], "environment.boxes.center");
      const Vec3 size = toVec3(r, b["size"], "environment.boxes.size");
      if ((size.array() <= 0).any()) r.fail(b["size"], "environment.boxes.size", "must be positive");
      box.half_extents = size / 2;
      if (b["rotation"]) box.pose.R = rotationFromVector(toVec3(r, b["rotation"], "environment.boxes.rotation"));
      env.boxes.push_back(box);
    }
  }
}

}  // namespace simplan::config
