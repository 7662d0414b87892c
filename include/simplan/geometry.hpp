#pragma once
// Collision geometry turned into contact vertices: mesh reading, convex hulls, primitive sampling.
// Everything here is load-time code; none of it runs in a simulation step.
#include <array>
#include <string>
#include <vector>

#include "simplan/spatial.hpp"

namespace simplan::geometry {

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

// Reads a triangle mesh in the file's own units (no scale applied). Binary and ASCII STL are told apart
// by file size (84 + 50 * n == size), never by a "solid" header; OBJ is read directly; any other format
// (DAE, ...) goes through assimp. Throws simplan::Error naming the file on any failure.
TriangleMesh readMesh(const std::string& path);

// Convex hull of a point set (qhull). `vertices` are a subset of the input points (exact copies);
// `faces` index into `vertices` and are wound counter-clockwise seen from outside; `planes` hold
// (n, d) with outward unit normal n such that n.x <= d for points inside. Degenerate inputs (fewer than
// 4 points, or all points on a plane or a line) give their extreme points in `vertices` and no faces.
struct ConvexHull {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> faces;
  std::vector<Eigen::Vector4d> planes;
};
ConvexHull convexHull(const std::vector<Vec3>& points);

// Surface samples of primitives in their own frame (centred at the origin; cylinder and capsule axes
// along z, as in URDF), spaced at most about `spacing` apart. Deterministic. A sphere smaller than
// spacing / 2 (including URDF's zero-radius "point" spheres) gives one vertex at its centre.
std::vector<Vec3> sampleBox(const Vec3& size, double spacing);
std::vector<Vec3> sampleSphere(double radius, double spacing);
std::vector<Vec3> sampleCylinder(double radius, double length, double spacing);
std::vector<Vec3> sampleCapsule(double radius, double length, double spacing);

// Farthest-point sampling: at most `budget` of the points. When the budget allows, the points
// farthest along the 26 directions of a cube's faces, edges and corners are kept first (a box keeps
// its corners, a sole its support polygon's); otherwise the first is the point farthest from the
// centroid. Each next one is the point farthest from those already kept (ties: the lowest index), so
// the rest spread evenly. `kept` holds input indices in increasing order; with budget >= the number
// of points every point is kept. `coverage` is the largest distance from a dropped point to its
// nearest kept point (0 when none is dropped): every dropped point lies within it of the kept
// points' convex hull, so reducing a hull this way moves its surface inwards by at most that much.
// Deterministic; budget must be >= 1.
struct PointSubset {
  std::vector<int> kept;
  double coverage = 0;
};
PointSubset farthestPointSubset(const std::vector<Vec3>& points, int budget);

struct Sphere {
  Vec3 center = Vec3::Zero();
  double radius = 0;
};
// A small enclosing sphere (not necessarily the minimal one): centre of the bounding box, radius to the
// farthest point. Empty input gives radius 0.
Sphere boundingSphere(const std::vector<Vec3>& points);

}  // namespace simplan::geometry
