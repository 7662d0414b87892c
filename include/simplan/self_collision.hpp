#pragma once
// Self-collision between the convex hulls of a robot's bodies (Body::hull, body frame).
//
// A hull is the convex hull of a body's contact vertices, so it is conservative: it covers the
// concave parts of a link too. Some non-adjacent hulls therefore overlap in every posture (on TALOS,
// hip-yaw with hip-pitch, shin with ankle-roll); selfCollisionPairs() drops the pairs that already
// intersect at a reference posture, which is how those are told apart from real collisions.
//
// hullsIntersect() and countSelfCollisions() allocate nothing and touch no shared state: call them
// from any number of threads.
#include <utility>
#include <vector>

#include "simplan/geometry.hpp"
#include "simplan/model.hpp"
#include "simplan/spatial.hpp"

namespace simplan {

// True when hull a placed at Xa (body frame in world) and hull b placed at Xb share a point.
// Touching within about 1e-8 m counts as intersecting. Flat and degenerate hulls (fewer than 4
// vertices, a plate, a segment, a point) work as long as one of the two hulls is a solid; two
// hulls that are both flat in a common plane may be reported apart. An empty hull intersects nothing.
bool hullsIntersect(const geometry::ConvexHull& a, const Pose& Xa, const geometry::ConvexHull& b,
                    const Pose& Xb);

struct SelfCollisionPairs {
  std::vector<std::pair<int, int>> pairs;                 // (first < second) body indices to check
  std::vector<std::pair<int, int>> ignored_at_reference;  // intersecting at the reference posture
};

// The body pairs worth checking, sorted: every pair of bodies that both have hull vertices, except
//   - adjacent bodies: the tree path between them passes only through bodies without vertices (a
//     parent and its child are adjacent; so are a pelvis and a hip link joined through a geometry-less
//     hip-yaw body), because a joint's neighbours overlap or touch at the joint by construction;
//   - the pairs in `ignore` (body indices, either order);
//   - the pairs whose hulls intersect at `body_poses_at_reference` (Data::oMb after
//     forwardKinematics at a posture known to be free of collisions); they are returned in
//     ignored_at_reference.
// Throws simplan::Error when body_poses_at_reference does not hold one pose per body or `ignore`
// names a body that does not exist.
SelfCollisionPairs selfCollisionPairs(const Model& model, const std::vector<Pose>& body_poses_at_reference,
                                      const std::vector<std::pair<int, int>>& ignore);

// Number of pairs in pairs.pairs whose hulls intersect at body_poses (one per body, e.g. Data::oMb).
// Bounding spheres (Body::bound) reject most pairs before the hulls are tested.
int countSelfCollisions(const Model& model, const std::vector<Pose>& body_poses, const SelfCollisionPairs& pairs);

}  // namespace simplan
