// Surface samples of URDF primitives. The point counts follow closed-form rules that other code
// reproduces to size its buffers, so every count below is computed exactly as those formulas are
// written (same operations, same order) and must not be "improved" independently.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "simplan/error.hpp"
#include "simplan/geometry.hpp"

namespace simplan::geometry {
namespace {

constexpr double kPi = std::numbers::pi;
// pi (3 - sqrt 5): successive spiral points turn by this, which spreads them without visible rows.
const double kGoldenAngle = kPi * (3.0 - std::sqrt(5.0));

// Ceiling that forgives round-off: 2.0000000001 (from e.g. 0.3 / 0.1 * 2) counts as 2, not 3.
int cl(double x) { return static_cast<int>(std::ceil(x - 1e-9)); }

void requirePositive(const char* function, const char* what, double value) {
  if (!(value > 0) || !std::isfinite(value))
    throw Error("", 0, "", std::string(function) + ": " + what + " must be positive and finite, got " + std::to_string(value));
}

void requireNonNegative(const char* function, const char* what, double value) {
  if (!(value >= 0) || !std::isfinite(value))
    throw Error("", 0, "", std::string(function) + ": " + what + " must be non-negative and finite, got " +
                               std::to_string(value));
}

// A primitive is sampled at the link's spacing, so its vertex count grows with its area: a sphere of
// 5 m where 5 cm was meant gives 200,000 vertices (found by fuzzing). Refuse, before allocating or
// casting the count to int, what no rollout could afford.
constexpr double kMaxSamples = 100000;

void requireAffordable(const char* function, double count, double spacing) {
  if (count > kMaxSamples)
    throw Error("", 0, "",
                std::string(function) + ": about " + std::to_string(static_cast<long long>(std::min(count, 1e18))) +
                    " contact vertices at spacing " + std::to_string(spacing) + " m, more than " +
                    std::to_string(static_cast<long>(kMaxSamples)) +
                    " per primitive; check its size, or give the link a larger spacing (geometry.link_spacing)");
}

// Point k of n on a unit-sphere golden-angle spiral; z runs from near +1 to near -1 in equal steps
// (equal steps in z are equal areas on a sphere).
Vec3 spiralPoint(int k, int n) {
  const double z = 1.0 - (2.0 * k + 1.0) / n;
  const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = kGoldenAngle * k;
  return Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
}

// The same spiral on the open upper unit hemisphere: z in (0, 1), never on the equator, which the
// capsule's cylinder rings already cover.
Vec3 hemisphereSpiralPoint(int k, int n) {
  const double z = 1.0 - (k + 0.5) / n;
  const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = kGoldenAngle * k;
  return Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
}

void addRing(std::vector<Vec3>& out, double radius, double z, int count) {
  for (int m = 0; m < count; ++m) {
    const double angle = 2 * kPi * m / count;
    out.emplace_back(radius * std::cos(angle), radius * std::sin(angle), z);
  }
}

// Side rings shared by cylinder and capsule.
void addSideRings(std::vector<Vec3>& out, double r, double L, double h) {
  const int na = std::max(8, cl(2 * kPi * r / h));
  const int nl = std::max(1, cl(L / h));
  for (int k = 0; k <= nl; ++k) addRing(out, r, -L / 2 + k * L / nl, na);
}

}  // namespace

std::vector<Vec3> sampleBox(const Vec3& size, double spacing) {
  requirePositive("sampleBox", "spacing", spacing);
  for (int a = 0; a < 3; ++a) requireNonNegative("sampleBox", "size", size[a]);
  const double h = spacing;
  {
    const double x = std::max(1.0, size.x() / h), y = std::max(1.0, size.y() / h), z = std::max(1.0, size.z() / h);
    requireAffordable("sampleBox", 2 * ((x + 1) * (y + 1) + (y + 1) * (z + 1) + (x + 1) * (z + 1)), h);
  }
  const int nx = std::max(1, cl(size.x() / h));
  const int ny = std::max(1, cl(size.y() / h));
  const int nz = std::max(1, cl(size.z() / h));
  std::vector<Vec3> out;
  out.reserve(size_t(nx + 1) * (ny + 1) * (nz + 1) - size_t(nx - 1) * (ny - 1) * (nz - 1));
  for (int i = 0; i <= nx; ++i) {
    const double x = (double(i) / nx - 0.5) * size.x();
    for (int j = 0; j <= ny; ++j) {
      const double y = (double(j) / ny - 0.5) * size.y();
      const bool onSide = i == 0 || i == nx || j == 0 || j == ny;
      // Off the x and y faces only the two z faces remain, so skip the interior of the column.
      for (int k = 0; k <= nz; k += (onSide || k == nz) ? 1 : nz) {
        out.emplace_back(x, y, (double(k) / nz - 0.5) * size.z());
      }
    }
  }
  return out;
}

std::vector<Vec3> sampleSphere(double radius, double spacing) {
  requirePositive("sampleSphere", "spacing", spacing);
  requireNonNegative("sampleSphere", "radius", radius);
  const double r = radius, h = spacing;
  if (r < h / 2) return {Vec3::Zero()};
  requireAffordable("sampleSphere", 4 * kPi * r * r / (h * h), h);
  const int n = std::max(12, cl(4 * kPi * r * r / (h * h)));
  std::vector<Vec3> out;
  out.reserve(n);
  for (int k = 0; k < n; ++k) out.push_back(r * spiralPoint(k, n));
  return out;
}

std::vector<Vec3> sampleCylinder(double radius, double length, double spacing) {
  requirePositive("sampleCylinder", "spacing", spacing);
  requireNonNegative("sampleCylinder", "radius", radius);
  requireNonNegative("sampleCylinder", "length", length);
  const double r = radius, L = length, h = spacing;
  requireAffordable("sampleCylinder", (2 * kPi * r / h + 8) * (L / h + 2) + 2 * (kPi * r * r / (h * h) + r / h + 1), h);
  std::vector<Vec3> out;
  addSideRings(out, r, L, h);
  const int nr = std::max(1, cl(r / h));
  for (const double z : {-L / 2, L / 2}) {
    out.emplace_back(0, 0, z);
    for (int m = 1; m < nr; ++m) addRing(out, r * m / nr, z, std::max(6, cl(2 * kPi * r * m / (nr * h))));
  }
  return out;
}

std::vector<Vec3> sampleCapsule(double radius, double length, double spacing) {
  requirePositive("sampleCapsule", "spacing", spacing);
  requireNonNegative("sampleCapsule", "radius", radius);
  requireNonNegative("sampleCapsule", "length", length);
  const double r = radius, L = length, h = spacing;
  requireAffordable("sampleCapsule", (2 * kPi * r / h + 8) * (L / h + 2) + 4 * kPi * r * r / (h * h), h);
  std::vector<Vec3> out;
  addSideRings(out, r, L, h);
  const int nh = std::max(6, cl(2 * kPi * r * r / (h * h)));
  for (int k = 0; k < nh; ++k) {
    const Vec3 u = hemisphereSpiralPoint(k, nh);
    out.emplace_back(r * u.x(), r * u.y(), L / 2 + r * u.z());
  }
  for (int k = 0; k < nh; ++k) {
    const Vec3 u = hemisphereSpiralPoint(k, nh);
    out.emplace_back(r * u.x(), r * u.y(), -L / 2 - r * u.z());
  }
  return out;
}

Sphere boundingSphere(const std::vector<Vec3>& points) {
  Sphere s;
  if (points.empty()) return s;
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  s.center = (lo + hi) / 2;
  for (const Vec3& p : points) s.radius = std::max(s.radius, (p - s.center).norm());
  return s;
}

}  // namespace simplan::geometry
