// Hull-hull intersection through libccd's GJK, and the list of body pairs a planner checks.
//
// Why GJK (ccdGJKIntersect) rather than MPR (ccdMPRIntersect), from libccd's source and a measurement:
//   - GJK decides "apart" exactly, when a support point fails to pass the origin. MPR gives up refining
//     its portal once a step advances by less than mpr_tolerance (absolute, 1e-4 by default) and then
//     reports "apart": against 100k random cube-box penetrations of 1e-6 to 1e-3 m it missed 66, GJK none.
//   - GJK honours max_iterations; MPR's refinement loop has no bound.
//   - GJK needs only support functions. MPR also needs a point inside the Minkowski difference (from a
//     centre function), which a flat hull against a flat hull may not have.
//   MPR was about 25% faster on the cubes; exactness is worth more to a planner than that.
// ccdGJKIntersect keeps its simplex on the stack and allocates nothing (only ccdGJKPenetration and
// ccdGJKSeparate build a heap polytope for EPA); valgrind counts the same heap allocations for 10 and
// for 10,000 calls.
#include "simplan/self_collision.hpp"

#include <limits>

#include <algorithm>
#include <string>

#include <ccd/ccd.h>

#include "simplan/error.hpp"

namespace simplan {
namespace {

// GJK on polytopes converges in a few tens of iterations; the bound only stops a cycle that round-off
// could cause when two hulls just touch, and such a pair is then reported apart.
constexpr unsigned long kMaxGjkIterations = 100;

// A hull placed in the world, as libccd's opaque object.
struct PlacedHull {
  const geometry::ConvexHull* hull;
  const Pose* pose;
};

// The vertex farthest along dir. The direction goes into the body frame (one 3x3 product) instead of
// every vertex coming out to the world. The argmax over the vertex set is the support point of its
// convex hull for any point set, so hulls without faces need no special case.
void support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto& o = *static_cast<const PlacedHull*>(obj);
  const Vec3 d_body = o.pose->R.transpose() * Vec3(dir->v[0], dir->v[1], dir->v[2]);
  const std::vector<Vec3>& v = o.hull->vertices;
  size_t best = 0;
  double best_dot = v[0].dot(d_body);
  for (size_t i = 1; i < v.size(); ++i) {
    const double dot = v[i].dot(d_body);
    if (dot > best_dot) {
      best_dot = dot;
      best = i;
    }
  }
  const Vec3 w = *o.pose * v[best];
  out->v[0] = w.x();
  out->v[1] = w.y();
  out->v[2] = w.z();
}

// Starting from a point of the Minkowski difference (one vertex of each hull) instead of libccd's fixed +x
// took about 7% fewer support calls on TALOS pairs that pass the broad phase (2% on humanoid32); the
// difference of centroids saved little more and costs a pass over both vertex sets.
void firstDirection(const void* obj1, const void* obj2, ccd_vec3_t* dir) {
  const auto& a = *static_cast<const PlacedHull*>(obj1);
  const auto& b = *static_cast<const PlacedHull*>(obj2);
  Vec3 d = (*a.pose * a.hull->vertices[0]) - (*b.pose * b.hull->vertices[0]);
  if (d.squaredNorm() == 0) d = Vec3::UnitX();
  dir->v[0] = d.x();
  dir->v[1] = d.y();
  dir->v[2] = d.z();
}

bool hasHull(const Body& b) { return !b.hull.vertices.empty(); }

// Whether every body strictly inside the tree path from a to b lacks vertices. A parent's index is
// smaller than its child's, so the larger of the two cursors is never an ancestor of the smaller: stepping
// it to its parent walks towards the common ancestor. A body is inside the path when the cursor lands
// on it before the other cursor does (the common ancestor is checked once, by whichever cursor gets there
// first, unless it is a or b itself).
bool adjacent(const Model& model, int a, int b) {
  int x = a, y = b;
  while (x != y) {
    int& moved = x > y ? x : y;
    moved = model.bodies[moved].parent;
    if (x != y && hasHull(model.bodies[moved])) return false;
  }
  return true;
}

std::pair<int, int> ordered(int a, int b) { return a < b ? std::pair(a, b) : std::pair(b, a); }

// Largest d.x over a placed hull's vertices (d in world axes).
double maxAlong(const geometry::ConvexHull& h, const Pose& X, const Vec3& d) {
  const Vec3 db = X.R.transpose() * d;
  double best = -std::numeric_limits<double>::infinity();
  for (const Vec3& v : h.vertices) best = std::max(best, v.dot(db));
  return best + d.dot(X.p);
}

}  // namespace

bool hullsIntersect(const geometry::ConvexHull& a, const Pose& Xa, const geometry::ConvexHull& b,
                    const Pose& Xb) {
  if (a.vertices.empty() || b.vertices.empty()) return false;
  const PlacedHull pa{&a, &Xa}, pb{&b, &Xb};
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.first_dir = firstDirection;
  ccd.support1 = support;
  ccd.support2 = support;
  ccd.max_iterations = kMaxGjkIterations;
  return ccdGJKIntersect(&pa, &pb, &ccd) != 0;
}

SelfCollisionPairs selfCollisionPairs(const Model& model, const std::vector<Pose>& body_poses_at_reference,
                                      const std::vector<std::pair<int, int>>& ignore) {
  const int n = model.nbody();
  if (static_cast<int>(body_poses_at_reference.size()) != n)
    throw Error("selfCollisionPairs: " + std::to_string(body_poses_at_reference.size()) +
                " reference poses for " + std::to_string(n) + " bodies");
  std::vector<std::pair<int, int>> ignored;
  for (const auto& [a, b] : ignore) {
    if (a < 0 || a >= n || b < 0 || b >= n)
      throw Error("selfCollisionPairs: ignored pair (" + std::to_string(a) + ", " + std::to_string(b) +
                  ") names a body outside [0, " + std::to_string(n) + ")");
    ignored.push_back(ordered(a, b));
  }
  std::sort(ignored.begin(), ignored.end());

  SelfCollisionPairs result;
  for (int a = 0; a < n; ++a) {
    if (!hasHull(model.bodies[a])) continue;
    for (int b = a + 1; b < n; ++b) {
      if (!hasHull(model.bodies[b]) || adjacent(model, a, b)) continue;
      if (std::binary_search(ignored.begin(), ignored.end(), std::pair(a, b))) continue;
      if (hullsIntersect(model.bodies[a].hull, body_poses_at_reference[a], model.bodies[b].hull,
                         body_poses_at_reference[b]))
        result.ignored_at_reference.emplace_back(a, b);
      else
        result.pairs.emplace_back(a, b);
    }
  }
  return result;
}

int countSelfCollisions(const Model& model, const std::vector<Pose>& body_poses, const SelfCollisionPairs& pairs) {
  int count = 0;
  int last_a = -1;
  // World centre of last_a's sphere: selfCollisionPairs() sorts by first body, so this is placed
  // once per body rather than once per pair.
  Vec3 ca = Vec3::Zero();
  for (const auto& [a, b] : pairs.pairs) {
    const Body& ba = model.bodies[a];
    const Body& bb = model.bodies[b];
    const Pose& Xa = body_poses[a];
    const Pose& Xb = body_poses[b];
    const double reach = ba.bound.radius + bb.bound.radius;
    if (a != last_a) ca = Xa * ba.bound.center, last_a = a;
    const Vec3 cb = Xb * bb.bound.center;
    if ((ca - cb).squaredNorm() > reach * reach) continue;
    // Most pairs whose spheres overlap are still apart along the line between their centres; that
    // axis proves it with two passes over the vertices, where GJK needs tens of support calls.
    const Vec3 d = cb - ca;
    if (maxAlong(ba.hull, Xa, d) < -maxAlong(bb.hull, Xb, -d)) continue;
    if (hullsIntersect(ba.hull, Xa, bb.hull, Xb)) ++count;
  }
  return count;
}

}  // namespace simplan
