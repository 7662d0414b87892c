// Tests for hull-hull intersection (libccd GJK) and the self-collision pair list.
//
// Besides closed forms for cubes, hullsIntersect is checked against an independent exact oracle: the
// separating axis theorem over face normals and edge-edge cross products, which decides intersection of
// two convex polytopes without iterating.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"
#include "simplan/geometry.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/self_collision.hpp"
#include "test_util.hpp"

using namespace simplan;
using geometry::ConvexHull;

namespace {

constexpr double kPi = std::numbers::pi;
const double kHalfDiagonal = std::sqrt(2.0) / 2.0;

Mat3 rotZ(double angle) { return Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix(); }
Mat3 rotX(double angle) { return Eigen::AngleAxisd(angle, Vec3::UnitX()).toRotationMatrix(); }
Pose at(const Vec3& p, const Mat3& R = Mat3::Identity()) { return Pose(R, p); }

ConvexHull box(const Vec3& size) {
  std::vector<Vec3> corners;
  for (int i = 0; i < 8; ++i)
    corners.push_back(0.5 * Vec3(i & 1 ? size.x() : -size.x(), i & 2 ? size.y() : -size.y(),
                                 i & 4 ? size.z() : -size.z()));
  return geometry::convexHull(corners);
}
ConvexHull unitCube() { return box(Vec3(1, 1, 1)); }

bool intersectBothWays(const ConvexHull& a, const Pose& Xa, const ConvexHull& b, const Pose& Xb) {
  const bool ab = hullsIntersect(a, Xa, b, Xb);
  EXPECT_EQ(ab, hullsIntersect(b, Xb, a, Xa)) << "argument order changed the answer";
  return ab;
}

// The separating-axis oracle needs the distinct face normals and edge directions (body frame); parallel
// ones are merged so that boxes cost 3 x 3 cross products instead of 18 x 18.
struct OracleHull {
  const ConvexHull* hull;
  std::vector<Vec3> normals, edges;
};

void addDirection(std::vector<Vec3>& dirs, const Vec3& d) {
  if (d.norm() < 1e-12) return;
  const Vec3 u = d.normalized();
  for (const Vec3& e : dirs)
    if (std::abs(e.dot(u)) > 1 - 1e-12) return;
  dirs.push_back(u);
}

OracleHull oracleHull(const ConvexHull& h) {
  OracleHull o{&h, {}, {}};
  for (const auto& plane : h.planes) addDirection(o.normals, plane.head<3>());
  for (const auto& f : h.faces)
    for (int k = 0; k < 3; ++k) addDirection(o.edges, h.vertices[f[(k + 1) % 3]] - h.vertices[f[k]]);
  return o;
}

// Largest gap between the two projections over every candidate axis: > 0 means apart (by at least that
// much), <= 0 means intersecting (the separating axis theorem says these axes suffice for polytopes).
double separation(const OracleHull& a, const Pose& Xa, const OracleHull& b, const Pose& Xb) {
  double best = -std::numeric_limits<double>::infinity();
  auto tryAxis = [&](const Vec3& n) {
    double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
    for (const Vec3& v : a.hull->vertices) {
      const double s = n.dot(Xa * v);
      amin = std::min(amin, s);
      amax = std::max(amax, s);
    }
    for (const Vec3& v : b.hull->vertices) {
      const double s = n.dot(Xb * v);
      bmin = std::min(bmin, s);
      bmax = std::max(bmax, s);
    }
    best = std::max(best, std::max(bmin - amax, amin - bmax));
  };
  for (const Vec3& n : a.normals) tryAxis(Xa.R * n);
  for (const Vec3& n : b.normals) tryAxis(Xb.R * n);
  for (const Vec3& ea : a.edges)
    for (const Vec3& eb : b.edges) {
      const Vec3 n = (Xa.R * ea).cross(Xb.R * eb);
      if (n.norm() > 1e-9) tryAxis(n.normalized());
    }
  return best;
}

// GJK reports contacts within about 1e-8 m as intersecting; the oracle is not asked about those.
constexpr double kAmbiguous = 1e-7;

Pose randomPose(std::mt19937& rng, double reach) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  q.normalize();
  return Pose(q.toRotationMatrix(), reach * Vec3(u(rng), u(rng), u(rng)));
}

ConvexHull randomHull(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.5, 0.5), scale(0.2, 1.0);
  const Vec3 s(scale(rng), scale(rng), scale(rng));
  const int n = std::uniform_int_distribution<int>(4, 14)(rng);
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) pts.push_back(Vec3(u(rng), u(rng), u(rng)).cwiseProduct(s));
  return geometry::convexHull(pts);
}

VecX posture(const Model& model, const std::vector<std::pair<std::string, double>>& joints,
             const VecX* base = nullptr) {
  VecX q = model.neutral();
  if (base) q.tail(model.nj()) = *base;
  for (const auto& [name, value] : joints) {
    const int j = model.jointIndex(name);
    EXPECT_GE(j, 0) << name;
    if (j >= 0) q[model.nbase_q + j] = value;
  }
  return q;
}

VecX namedPosture(const Model& model, const std::string& name) {
  VecX q = model.neutral();
  q.segment(model.nbase_q, model.nj()) = model.postures.at(name);
  return q;
}

const std::vector<Pose>& posesAt(const Model& model, Data& data, const VecX& q) {
  forwardKinematics(model, data, q);
  return data.oMb;
}

bool hasVertices(const Model& model, int b) { return !model.bodies[b].hull.vertices.empty(); }

// Adjacency by its definition, computed differently from the library: the tree path is the two ancestor
// chains up to their first common body.
bool adjacentByPath(const Model& model, int a, int b) {
  auto chain = [&](int x) {
    std::vector<int> c;
    for (; x >= 0; x = model.bodies[x].parent) c.push_back(x);
    return c;
  };
  const std::vector<int> ca = chain(a), cb = chain(b);
  int lca = -1;
  for (int x : ca)
    if (std::find(cb.begin(), cb.end(), x) != cb.end()) {
      lca = x;
      break;
    }
  std::vector<int> interior;
  for (int x : ca) {
    if (x == lca) break;
    interior.push_back(x);
  }
  for (int x : cb) {
    if (x == lca) break;
    interior.push_back(x);
  }
  interior.push_back(lca);
  for (int x : interior)
    if (x != a && x != b && hasVertices(model, x)) return false;
  return true;
}

int bruteForceCount(const Model& model, const std::vector<Pose>& X, const SelfCollisionPairs& pairs) {
  int n = 0;
  for (const auto& [a, b] : pairs.pairs)
    n += hullsIntersect(model.bodies[a].hull, X[a], model.bodies[b].hull, X[b]);
  return n;
}

bool contains(const std::vector<std::pair<int, int>>& v, int a, int b) {
  return std::find(v.begin(), v.end(), std::pair(std::min(a, b), std::max(a, b))) != v.end();
}

// ---------------------------------------------------------------------------------------------------

TEST(HullsIntersect, UnitCubesAlongX) {
  const ConvexHull c = unitCube();
  ASSERT_EQ(c.vertices.size(), 8u);
  EXPECT_TRUE(intersectBothWays(c, at(Vec3::Zero()), c, at(Vec3(0.9, 0, 0))));
  EXPECT_FALSE(intersectBothWays(c, at(Vec3::Zero()), c, at(Vec3(1.1, 0, 0))));
  EXPECT_TRUE(intersectBothWays(c, at(Vec3::Zero()), c, at(Vec3(-0.9, 0, 0))));
  EXPECT_FALSE(intersectBothWays(c, at(Vec3::Zero()), c, at(Vec3(0, 0, -1.1))));
  // Both moved: only the relative pose may matter.
  EXPECT_TRUE(intersectBothWays(c, at(Vec3(5, -3, 2)), c, at(Vec3(5.9, -3, 2))));
  EXPECT_FALSE(intersectBothWays(c, at(Vec3(5, -3, 2)), c, at(Vec3(6.1, -3, 2))));
}

// Axis-aligned unit cubes intersect exactly when every offset component is at most 1.
TEST(HullsIntersect, AxisAlignedCubesMatchClosedForm) {
  const ConvexHull c = unitCube();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.6, 1.6);
  int hits = 0, misses = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vec3 d(u(rng), u(rng), u(rng));
    const double worst = d.cwiseAbs().maxCoeff();
    if (std::abs(worst - 1) < kAmbiguous) continue;
    const bool expected = worst < 1;
    ASSERT_EQ(hullsIntersect(c, at(Vec3::Zero()), c, at(d)), expected) << d.transpose();
    (expected ? hits : misses)++;
  }
  EXPECT_GT(hits, 300);
  EXPECT_GT(misses, 300);
}

// A cube turned 45 degrees about z reaches sqrt(2)/2 along x with a vertical edge, which meets the
// other cube's face at 0.5 + sqrt(2)/2 = 1.2071.
TEST(HullsIntersect, RotatedCubesMatchClosedForm) {
  const ConvexHull c = unitCube();
  const Pose X0 = at(Vec3::Zero());
  EXPECT_TRUE(intersectBothWays(c, X0, c, at(Vec3(1.2, 0, 0), rotZ(kPi / 4))));
  EXPECT_FALSE(intersectBothWays(c, X0, c, at(Vec3(1.25, 0, 0), rotZ(kPi / 4))));
  // Off-centre in y and z the edge still lands on the face.
  EXPECT_TRUE(intersectBothWays(c, X0, c, at(Vec3(1.2, 0.3, -0.2), rotZ(kPi / 4))));
  EXPECT_FALSE(intersectBothWays(c, X0, c, at(Vec3(1.25, 0.3, -0.2), rotZ(kPi / 4))));
  // Both turned: two diamonds meet edge to edge at sqrt(2).
  EXPECT_TRUE(intersectBothWays(c, at(Vec3::Zero(), rotZ(kPi / 4)), c, at(Vec3(1.40, 0, 0), rotZ(kPi / 4))));
  EXPECT_FALSE(intersectBothWays(c, at(Vec3::Zero(), rotZ(kPi / 4)), c, at(Vec3(1.43, 0, 0), rotZ(kPi / 4))));

  for (double d = 0.80; d < 1.60; d += 0.0125) {
    const double gap = d - (0.5 + kHalfDiagonal);
    if (std::abs(gap) < kAmbiguous) continue;
    EXPECT_EQ(hullsIntersect(c, X0, c, at(Vec3(d, 0, 0), rotZ(kPi / 4))), gap < 0) << "d = " << d;
    EXPECT_EQ(hullsIntersect(c, X0, c, at(Vec3(0, d, 0), rotX(kPi / 4))), gap < 0) << "d = " << d;
  }
}

TEST(HullsIntersect, RandomHullsAgreeWithSeparatingAxisOracle) {
  std::mt19937 rng(12345);
  int hits = 0, misses = 0, compared = 0;
  for (int k = 0; k < 1500; ++k) {
    const ConvexHull a = randomHull(rng), b = randomHull(rng);
    ASSERT_FALSE(a.faces.empty());
    ASSERT_FALSE(b.faces.empty());
    const Pose Xa = randomPose(rng, 0.4), Xb = randomPose(rng, 0.4);
    const double sep = separation(oracleHull(a), Xa, oracleHull(b), Xb);
    if (std::abs(sep) < kAmbiguous) continue;
    ++compared;
    ASSERT_EQ(intersectBothWays(a, Xa, b, Xb), sep < 0) << "trial " << k << " separation " << sep;
    (sep < 0 ? hits : misses)++;
  }
  EXPECT_GT(compared, 1400);
  EXPECT_GT(hits, 200);
  EXPECT_GT(misses, 200);
}

// Penetrations far shallower than any tolerance an iterative method might use (MPR's default 1e-4).
TEST(HullsIntersect, ShallowPenetrationAndGapAreTold) {
  const ConvexHull c = unitCube();
  const ConvexHull small = box(Vec3(0.2, 0.2, 0.2));
  std::mt19937 rng(3);
  for (int k = 0; k < 500; ++k) {
    Pose Xb = randomPose(rng, 0);
    double min_x = 1e300;
    for (const Vec3& v : small.vertices) min_x = std::min(min_x, (Xb.R * v).x());
    const double depth = (k % 2 ? 1 : -1) * std::pow(10.0, -3.0 - 3.0 * (k % 7) / 6.0);  // 1e-3 .. 1e-6
    Xb.p = Vec3(0.5 - min_x - depth, 0.1, -0.1);
    ASSERT_EQ(hullsIntersect(c, at(Vec3::Zero()), small, Xb), depth > 0) << "depth " << depth;
  }
}

// A square plate has no interior and no faces; the support function over its four corners still works.
TEST(HullsIntersect, FlatAndDegenerateHulls) {
  const ConvexHull plate = geometry::convexHull({Vec3(-0.5, -0.5, 0), Vec3(0.5, -0.5, 0), Vec3(0.5, 0.5, 0),
                                                 Vec3(-0.5, 0.5, 0)});
  ASSERT_EQ(plate.vertices.size(), 4u);
  ASSERT_TRUE(plate.faces.empty());
  const ConvexHull c = unitCube();
  const Pose X0 = at(Vec3::Zero());
  // The plate's plane cuts the cube, or passes above it.
  EXPECT_TRUE(intersectBothWays(plate, at(Vec3(0, 0, 0.4)), c, X0));
  EXPECT_FALSE(intersectBothWays(plate, at(Vec3(0, 0, 0.6)), c, X0));
  EXPECT_TRUE(intersectBothWays(plate, at(Vec3(0, 0, -0.45)), c, X0));
  // Sideways in its own plane: overlap [0.4, 0.5] in x, or a gap of 0.1.
  EXPECT_TRUE(intersectBothWays(plate, at(Vec3(0.9, 0, 0)), c, X0));
  EXPECT_FALSE(intersectBothWays(plate, at(Vec3(1.1, 0, 0)), c, X0));
  // Turned 45 degrees in its plane its corner reaches sqrt(2)/2, as for the cube.
  EXPECT_TRUE(intersectBothWays(plate, at(Vec3(1.2, 0, 0), rotZ(kPi / 4)), c, X0));
  EXPECT_FALSE(intersectBothWays(plate, at(Vec3(1.25, 0, 0), rotZ(kPi / 4)), c, X0));
  // Stood up in the xz plane, moved along its normal.
  EXPECT_TRUE(intersectBothWays(plate, at(Vec3(0, 0.45, 0), rotX(kPi / 2)), c, X0));
  EXPECT_FALSE(intersectBothWays(plate, at(Vec3(0, 0.55, 0), rotX(kPi / 2)), c, X0));

  // A segment through the cube has no vertex inside it.
  const ConvexHull segment = geometry::convexHull({Vec3(-2, 0, 0), Vec3(2, 0, 0)});
  ASSERT_EQ(segment.vertices.size(), 2u);
  EXPECT_TRUE(intersectBothWays(segment, at(Vec3(0, 0.3, 0.3)), c, X0));
  EXPECT_FALSE(intersectBothWays(segment, at(Vec3(0, 0.6, 0)), c, X0));
  EXPECT_TRUE(intersectBothWays(segment, at(Vec3(0, 0, 0), rotZ(1.0)), c, X0));

  const ConvexHull point = geometry::convexHull({Vec3(0, 0, 0)});
  ASSERT_EQ(point.vertices.size(), 1u);
  EXPECT_TRUE(intersectBothWays(point, at(Vec3(0.4, -0.4, 0.4)), c, X0));
  EXPECT_FALSE(intersectBothWays(point, at(Vec3(0.6, 0, 0)), c, X0));

  EXPECT_FALSE(intersectBothWays(ConvexHull{}, X0, c, X0));
}

TEST(HullsIntersect, Deterministic) {
  std::mt19937 rng(99);
  std::vector<ConvexHull> hulls;
  std::vector<Pose> poses;
  for (int k = 0; k < 200; ++k) {
    hulls.push_back(randomHull(rng));
    poses.push_back(randomPose(rng, 0.6));
  }
  std::vector<bool> first;
  for (int k = 0; k + 1 < 200; ++k) first.push_back(hullsIntersect(hulls[k], poses[k], hulls[k + 1], poses[k + 1]));
  for (int repeat = 0; repeat < 3; ++repeat)
    for (int k = 0; k + 1 < 200; ++k)
      ASSERT_EQ(hullsIntersect(hulls[k], poses[k], hulls[k + 1], poses[k + 1]), first[k]) << k;
}

// ---------------------------------------------------------------------------------------------------

class SelfCollisionHumanoid32 : public ::testing::Test {
 protected:
  void SetUp() override { pairs_ = selfCollisionPairs(model_, posesAt(model_, data_, model_.neutral()), {}); }
  int body(const std::string& name) const {
    const int b = model_.bodyIndex(name);
    EXPECT_GE(b, 0) << name;
    return b;
  }
  int count(const VecX& q) { return countSelfCollisions(model_, posesAt(model_, data_, q), pairs_); }

  const Model model_ = loadRobot("humanoid32");
  Data data_{model_};
  SelfCollisionPairs pairs_;
};

TEST_F(SelfCollisionHumanoid32, PairsFollowTheAdjacencyRule) {
  const Model& m = model_;
  ASSERT_FALSE(pairs_.pairs.empty());
  EXPECT_TRUE(pairs_.ignored_at_reference.empty()) << "humanoid32's hulls should be apart when standing straight";
  EXPECT_TRUE(std::is_sorted(pairs_.pairs.begin(), pairs_.pairs.end()));
  std::set<std::pair<int, int>> listed;
  for (const auto& p : pairs_.pairs) {
    const auto [a, b] = p;
    EXPECT_LT(a, b);
    EXPECT_NE(m.bodies[b].parent, a) << m.bodies[a].name << " is the parent of " << m.bodies[b].name;
    EXPECT_TRUE(hasVertices(m, a) && hasVertices(m, b));
    EXPECT_TRUE(listed.insert(p).second) << "duplicate pair";
  }
  std::set<std::pair<int, int>> expected;
  for (int a = 0; a < m.nbody(); ++a)
    for (int b = a + 1; b < m.nbody(); ++b)
      if (hasVertices(m, a) && hasVertices(m, b) && !adjacentByPath(m, a, b)) expected.insert({a, b});
  EXPECT_EQ(listed, expected);

  // Through geometry-less joint bodies: l_hip_y_link, torso_y_link, l_wrist_y_link + l_wrist_r_link,
  // l_shoulder_p_link.
  EXPECT_FALSE(contains(pairs_.pairs, body("pelvis"), body("l_hip_r_link")));
  EXPECT_FALSE(contains(pairs_.pairs, body("pelvis"), body("chest")));
  EXPECT_FALSE(contains(pairs_.pairs, body("l_forearm"), body("l_hand")));
  EXPECT_FALSE(contains(pairs_.pairs, body("l_collar"), body("l_shoulder_r_link")));
  // A body with vertices in between breaks adjacency, even across the root.
  EXPECT_TRUE(contains(pairs_.pairs, body("pelvis"), body("l_thigh")));
  EXPECT_TRUE(contains(pairs_.pairs, body("l_hip_r_link"), body("r_hip_r_link")));
  EXPECT_TRUE(contains(pairs_.pairs, body("l_hand"), body("l_thigh")));
  EXPECT_TRUE(contains(pairs_.pairs, body("l_hand"), body("chest")));
}

TEST_F(SelfCollisionHumanoid32, IgnoreListAndBadInput) {
  const Model& m = model_;
  const std::vector<Pose> X = posesAt(m, data_, m.neutral());
  const int hand = body("l_hand"), thigh = body("l_thigh");
  const SelfCollisionPairs p = selfCollisionPairs(m, X, {{thigh, hand}});
  EXPECT_FALSE(contains(p.pairs, hand, thigh));
  EXPECT_FALSE(contains(p.ignored_at_reference, hand, thigh));
  EXPECT_EQ(p.pairs.size() + 1, pairs_.pairs.size());
  EXPECT_THROW(selfCollisionPairs(m, X, {{0, m.nbody()}}), Error);
  EXPECT_THROW(selfCollisionPairs(m, std::vector<Pose>(X.begin(), X.end() - 1), {}), Error);
}

TEST_F(SelfCollisionHumanoid32, NamedPosturesAreFree) {
  for (const char* name : {"stand", "kneel"}) {
    ASSERT_TRUE(model_.postures.count(name)) << name;
    EXPECT_EQ(count(namedPosture(model_, name)), 0) << name;
  }
  EXPECT_EQ(count(model_.neutral()), 0);
}

// Found by a grid search over the left arm's joints from "stand": the shoulder pitched forward, the
// upper arm turned inward and the elbow bent fold the hand into the chest; the neighbourhood of +-0.1 rad
// in shoulder pitch and elbow collides as well, so the test does not sit on a boundary.
TEST_F(SelfCollisionHumanoid32, HandFoldedIntoChestIsDetected) {
  const VecX stand = model_.postures.at("stand");
  const int hand = body("l_hand"), chest = body("chest");
  for (double dp : {-0.1, 0.0, 0.1})
    for (double de : {-0.1, 0.0, 0.1}) {
      const VecX q = posture(model_,
                             {{"l_shoulder_p", -0.75 + dp}, {"l_shoulder_r", 0.4}, {"l_shoulder_y", -1.8},
                              {"l_elbow_p", -2.0 + de}},
                             &stand);
      const int n = count(q);
      EXPECT_GT(n, 0) << dp << " " << de;
      EXPECT_EQ(n, bruteForceCount(model_, data_.oMb, pairs_));
      EXPECT_TRUE(hullsIntersect(model_.bodies[hand].hull, data_.oMb[hand], model_.bodies[chest].hull,
                                 data_.oMb[chest]));
    }
  // Mirrored onto the right arm: the same count.
  const VecX l = posture(model_,
                         {{"l_shoulder_p", -0.75}, {"l_shoulder_r", 0.4}, {"l_shoulder_y", -1.8}, {"l_elbow_p", -2.0}},
                         &stand);
  const VecX r = posture(model_,
                         {{"r_shoulder_p", -0.75}, {"r_shoulder_r", -0.4}, {"r_shoulder_y", 1.8}, {"r_elbow_p", -2.0}},
                         &stand);
  EXPECT_EQ(count(l), count(r));
}

// Every pair the spheres reject must be apart, and every surviving pair must agree with the oracle.
TEST_F(SelfCollisionHumanoid32, RandomPosturesAgreeWithOracle) {
  const Model& m = model_;
  for (int b = 0; b < m.nbody(); ++b)
    for (const Vec3& v : m.bodies[b].hull.vertices)
      ASSERT_LE((v - m.bodies[b].bound.center).norm(), m.bodies[b].bound.radius + 1e-12) << m.bodies[b].name;
  std::vector<OracleHull> oracle;
  for (const Body& b : m.bodies) oracle.push_back(oracleHull(b.hull));
  for (const auto& [a, b] : pairs_.pairs) ASSERT_FALSE(m.bodies[a].hull.faces.empty() || m.bodies[b].hull.faces.empty());

  std::mt19937 rng(2024);
  int postures = 0, total = 0;
  for (int k = 0; k < 60; ++k) {
    const std::vector<Pose>& X = posesAt(m, data_, test::randomState(m, rng).q);
    int expected = 0;
    bool ambiguous = false;
    for (const auto& [a, b] : pairs_.pairs) {
      const Body &ba = m.bodies[a], &bb = m.bodies[b];
      const double reach = ba.bound.radius + bb.bound.radius;
      if ((X[a] * ba.bound.center - X[b] * bb.bound.center).norm() > reach) continue;
      const double sep = separation(oracle[a], X[a], oracle[b], X[b]);
      ambiguous = ambiguous || std::abs(sep) < kAmbiguous;
      expected += sep < 0;
    }
    if (ambiguous) continue;
    ++postures;
    total += expected;
    ASSERT_EQ(countSelfCollisions(m, X, pairs_), expected) << "posture " << k;
  }
  EXPECT_GT(postures, 50);
  EXPECT_GT(total, 20) << "random postures should collide now and then";
}

TEST_F(SelfCollisionHumanoid32, Deterministic) {
  const SelfCollisionPairs again = selfCollisionPairs(model_, posesAt(model_, data_, model_.neutral()), {});
  EXPECT_EQ(again.pairs, pairs_.pairs);
  EXPECT_EQ(again.ignored_at_reference, pairs_.ignored_at_reference);
  std::mt19937 rng(5);
  for (int k = 0; k < 20; ++k) {
    const VecX q = test::randomState(model_, rng).q;
    const int n = count(q);
    for (int repeat = 0; repeat < 3; ++repeat) ASSERT_EQ(count(q), n);
  }
}

// ---------------------------------------------------------------------------------------------------

// TALOS's per-link hulls overlap by design in some non-adjacent pairs (robots/README.md): those must be
// found at the neutral posture and left out of the checked list.
TEST(SelfCollisionTalos, OverlapsAtNeutralAreIgnored) {
  const std::string shared = test::sharedRobotsDir();
  const std::string urdf = shared + "/talos/urdf/talos_reduced.urdf";
  if (shared.empty() || !std::filesystem::exists(urdf)) GTEST_SKIP() << "no TALOS at " << urdf;
  LoadOptions options;
  options.package_paths["talos_data"] = shared + "/talos";
  const Model m = loadRobot(urdf, options);
  Data data(m);
  const std::vector<Pose> X0 = posesAt(m, data, m.neutral());
  const SelfCollisionPairs pairs = selfCollisionPairs(m, X0, {});
  ASSERT_FALSE(pairs.pairs.empty());
  ASSERT_FALSE(pairs.ignored_at_reference.empty());
  for (const auto& [a, b] : pairs.ignored_at_reference) {
    EXPECT_TRUE(hullsIntersect(m.bodies[a].hull, X0[a], m.bodies[b].hull, X0[b]));
    EXPECT_NE(m.bodies[b].parent, a);
    EXPECT_FALSE(contains(pairs.pairs, a, b));
  }
  EXPECT_EQ(countSelfCollisions(m, X0, pairs), 0);
  // The examples robots/README.md names: hip-yaw with hip-pitch, shin with ankle-roll, the base with the
  // upper torso, wrist with thigh.
  auto ignored = [&](const char* x, const char* y) {
    return contains(pairs.ignored_at_reference, m.bodyIndex(x), m.bodyIndex(y));
  };
  EXPECT_TRUE(ignored("leg_left_1_link", "leg_left_3_link"));
  EXPECT_TRUE(ignored("leg_right_4_link", "leg_right_6_link"));
  EXPECT_TRUE(ignored("base_link", "torso_2_link"));
  EXPECT_TRUE(ignored("arm_left_7_link", "leg_left_3_link"));

  // Random postures: the broad phase never drops a pair the hulls say intersects.
  std::mt19937 rng(11);
  int total = 0;
  for (int k = 0; k < 40; ++k) {
    const std::vector<Pose>& X = posesAt(m, data, test::randomState(m, rng).q);
    const int n = countSelfCollisions(m, X, pairs);
    EXPECT_EQ(n, bruteForceCount(m, X, pairs)) << "posture " << k;
    EXPECT_EQ(countSelfCollisions(m, X, pairs), n);
    total += n;
  }
  EXPECT_GT(total, 0);
}

}  // namespace
