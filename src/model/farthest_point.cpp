// Farthest-point sampling of contact vertices (overlay `geometry.max_vertices`). A dense mesh hull
// gives a link hundreds of vertices where a few dozen describe how it meets the ground; this keeps
// the few dozen that bound the shape best in the sense that matters here: how far the kept hull's
// surface can lie inside the full one.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "simplan/error.hpp"
#include "simplan/geometry.hpp"

namespace simplan::geometry {

namespace {

// The point farthest along each of the 26 directions of a cube's faces, edges and corners (ties: the
// lowest index), without repeats, in direction order. On a box these are its corners; on a sole, the
// corners of its support polygon. Distances alone would not keep them: on an elongated box the third
// farthest point is the middle of a long edge, not a corner.
std::vector<int> extremePoints(const std::vector<Vec3>& points) {
  std::vector<int> out;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) {
        if (x == 0 && y == 0 && z == 0) continue;
        const Vec3 d(x, y, z);
        int best = 0;
        for (int i = 1; i < static_cast<int>(points.size()); ++i)
          if (d.dot(points[i]) > d.dot(points[best])) best = i;
        if (std::find(out.begin(), out.end(), best) == out.end()) out.push_back(best);
      }
  return out;
}

}  // namespace

PointSubset farthestPointSubset(const std::vector<Vec3>& points, int budget) {
  if (budget < 1) throw Error("", 0, "", "farthestPointSubset: the budget must be at least 1");
  PointSubset out;
  const int n = static_cast<int>(points.size());
  if (n <= budget) {
    for (int i = 0; i < n; ++i) out.kept.push_back(i);
    return out;
  }
  // dist2[i]: squared distance from point i to its nearest kept point, 0 once kept. Without room for
  // all extreme points, the first pick is the point farthest from the centroid instead.
  std::vector<double> dist2(n, std::numeric_limits<double>::infinity());
  std::vector<char> keep(n, 0);
  auto add = [&](int pick) {
    keep[pick] = 1;
    for (int i = 0; i < n; ++i) dist2[i] = keep[i] ? 0 : std::min(dist2[i], (points[i] - points[pick]).squaredNorm());
  };
  int kept = 0;
  if (const std::vector<int> extremes = extremePoints(points); static_cast<int>(extremes.size()) <= budget) {
    for (int e : extremes) add(e);
    kept = static_cast<int>(extremes.size());
  } else {
    Vec3 centroid = Vec3::Zero();
    for (const Vec3& p : points) centroid += p;
    centroid /= n;
    int first = 0;
    for (int i = 1; i < n; ++i)
      if ((points[i] - centroid).squaredNorm() > (points[first] - centroid).squaredNorm()) first = i;
    add(first);
    kept = 1;
  }
  for (; kept < budget; ++kept) {
    int pick = -1;
    for (int i = 0; i < n; ++i)
      if (!keep[i] && (pick < 0 || dist2[i] > dist2[pick])) pick = i;
    add(pick);
  }
  double worst = 0;
  for (int i = 0; i < n; ++i) {
    if (keep[i]) out.kept.push_back(i);
    else worst = std::max(worst, dist2[i]);
  }
  out.coverage = std::sqrt(worst);
  return out;
}

}  // namespace simplan::geometry
