// Convex hulls through qhull's reentrant C API. Flat inputs (a plate, a line, a point) are handled here
// before qhull sees them, because qhull reports them as errors rather than as lower-dimensional hulls.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include "simplan/error.hpp"
#include "simplan/geometry.hpp"

namespace simplan::geometry {
namespace {

// Relative to the bounding-box extent: below this a point set counts as flat. Far above double
// round-off, far below any real part's thickness.
constexpr double kFlatTolerance = 1e-10;

bool lexLess(const Vec3& a, const Vec3& b) {
  return std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z());
}

// Exact duplicates would only make qhull's job harder; first occurrences are kept in input order so that
// the result does not depend on how equal points happen to be arranged.
std::vector<Vec3> uniquePoints(const std::vector<Vec3>& points) {
  std::vector<int> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return lexLess(points[a], points[b]); });
  std::vector<char> keep(points.size(), 0);
  for (size_t k = 0; k < order.size(); ++k)
    if (k == 0 || points[order[k]] != points[order[k - 1]]) keep[order[k]] = 1;
  std::vector<Vec3> unique;
  for (size_t i = 0; i < points.size(); ++i)
    if (keep[i]) unique.push_back(points[i]);
  return unique;
}

// Andrew's monotone chain in the plane through `origin` spanned by e1, e2; counter-clockwise about
// e1 x e2. Boundary points within the flatness tolerance of a hull edge are dropped: projected into the
// plane, points of a straight edge are straight only up to round-off, and they are not corners.
std::vector<Vec3> planarHull(const std::vector<Vec3>& pts, const Vec3& origin, const Vec3& e1, const Vec3& e2,
                             double scale) {
  struct P2 {
    double u, v;
    int index;
  };
  std::vector<P2> q;
  q.reserve(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec3 d = pts[i] - origin;
    q.push_back({e1.dot(d), e2.dot(d), static_cast<int>(i)});
  }
  std::sort(q.begin(), q.end(),
            [](const P2& a, const P2& b) { return std::tie(a.u, a.v, a.index) < std::tie(b.u, b.v, b.index); });
  // True unless `a` lies clearly to the left of o -> b (cross = |ob| times a's distance from line ob).
  const double tol = kFlatTolerance * scale;
  auto notLeft = [tol](const P2& o, const P2& a, const P2& b) {
    const double cross = (a.u - o.u) * (b.v - o.v) - (a.v - o.v) * (b.u - o.u);
    return cross <= tol * std::hypot(b.u - o.u, b.v - o.v);
  };
  std::vector<P2> chain(2 * q.size());
  size_t k = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    while (k >= 2 && notLeft(chain[k - 2], chain[k - 1], q[i])) --k;
    chain[k++] = q[i];
  }
  for (size_t i = q.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && notLeft(chain[k - 2], chain[k - 1], q[i])) --k;
    chain[k++] = q[i];
  }
  std::vector<Vec3> hull;
  for (size_t i = 0; i + 1 < k; ++i) hull.push_back(pts[chain[i].index]);
  return hull;
}

// Frame of the first three "spread" points: `line` along the longest bounding-box axis, `normal`
// perpendicular to the plane through the point farthest from that line. Distances tell the dimension.
struct Spread {
  Vec3 origin, line, normal;
  double lineOffset = 0, planeOffset = 0, scale = 0;
};

Spread measureSpread(const std::vector<Vec3>& pts) {
  Spread s;
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  int axis;
  s.scale = (hi - lo).maxCoeff(&axis);
  size_t a = 0, b = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (pts[i][axis] < pts[a][axis]) a = i;
    if (pts[i][axis] > pts[b][axis]) b = i;
  }
  s.origin = pts[a];
  s.line = (pts[b] - pts[a]).stableNormalized();
  Vec3 far = s.origin;
  for (const Vec3& p : pts) {
    const Vec3 d = p - s.origin;
    const double off = (d - s.line.dot(d) * s.line).stableNorm();
    if (off > s.lineOffset) {
      s.lineOffset = off;
      far = p;
    }
  }
  if (s.lineOffset <= kFlatTolerance * s.scale) return s;
  s.normal = s.line.cross(far - s.origin).stableNormalized();
  for (const Vec3& p : pts) s.planeOffset = std::max(s.planeOffset, std::abs(s.normal.dot(p - s.origin)));
  return s;
}

ConvexHull segmentHull(const std::vector<Vec3>& pts, const Spread& s) {
  size_t lo = 0, hi = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double t = s.line.dot(pts[i] - s.origin);
    if (t < s.line.dot(pts[lo] - s.origin)) lo = i;
    if (t > s.line.dot(pts[hi] - s.origin)) hi = i;
  }
  ConvexHull hull;
  hull.vertices = {pts[lo], pts[hi]};
  return hull;
}

ConvexHull flatHull(const std::vector<Vec3>& pts, const Spread& s) {
  ConvexHull hull;
  hull.vertices = planarHull(pts, s.origin, s.line, s.normal.cross(s.line), s.scale);
  return hull;
}

// Owns one qhull run so that its memory is released on every path, including exceptions thrown while
// the result is being copied out.
class QhullRun {
 public:
  QhullRun() : qh_(std::make_unique<qhT>()) {
    // qhull writes diagnostics (and, without a sink, complaints about having none) to its error file;
    // stderr is no place for them in a library.
    sink_ = std::fopen("/dev/null", "w");
    if (!sink_) sink_ = std::tmpfile();
    qh_zero(qh_.get(), sink_);
  }
  ~QhullRun() {
    qh_freeqhull(qh_.get(), !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh_.get(), &curlong, &totlong);
    if (sink_) std::fclose(sink_);
  }
  QhullRun(const QhullRun&) = delete;
  QhullRun& operator=(const QhullRun&) = delete;

  // Returns false when qhull gives up (in practice: input flatter than its own precision allows).
  bool run(std::vector<coordT>& coords) {
    // Qt: triangulated output, so coplanar merged facets come out as triangles sharing one plane.
    char options[] = "qhull Qt";
    const int n = static_cast<int>(coords.size() / 3);
    return qh_new_qhull(qh_.get(), 3, n, coords.data(), False, options, nullptr, sink_) == 0;
  }
  qhT* get() { return qh_.get(); }

 private:
  std::unique_ptr<qhT> qh_;
  std::FILE* sink_ = nullptr;
};

// Answers max_p n.p over the input points exactly, without testing every point against every plane
// (which dominated hull time on 10k-facet meshes): a box tree over the points, pruned by each box's own
// support value. Dot products are always summed in the same order and rounding is monotone, so a box's
// support is never below the computed value of any point inside it, and pruning cannot change the result.
class SupportTree {
 public:
  explicit SupportTree(const std::vector<Vec3>& pts) : pts_(pts), order_(pts.size()) {
    std::iota(order_.begin(), order_.end(), 0);
    nodes_.reserve(2 * pts.size() / kLeafSize + 2);
    build(0, static_cast<int>(pts.size()));
  }

  // `best` is a known lower bound (for example a value attained by a hull vertex).
  double maxDot(const Vec3& n, double best) const {
    visit(0, n, best);
    return best;
  }

 private:
  static constexpr int kLeafSize = 16;
  struct Node {
    Vec3 lo, hi;
    int begin, end, left = -1, right = -1;
  };

  static double dot(const Vec3& n, const Vec3& p) { return n.x() * p.x() + n.y() * p.y() + n.z() * p.z(); }
  static double support(const Vec3& n, const Node& b) {
    return (n.x() >= 0 ? n.x() * b.hi.x() : n.x() * b.lo.x()) + (n.y() >= 0 ? n.y() * b.hi.y() : n.y() * b.lo.y()) +
           (n.z() >= 0 ? n.z() * b.hi.z() : n.z() * b.lo.z());
  }

  int build(int begin, int end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back({pts_[order_[begin]], pts_[order_[begin]], begin, end});
    Vec3 lo = nodes_[id].lo, hi = nodes_[id].hi;
    for (int i = begin; i < end; ++i) {
      lo = lo.cwiseMin(pts_[order_[i]]);
      hi = hi.cwiseMax(pts_[order_[i]]);
    }
    nodes_[id].lo = lo;
    nodes_[id].hi = hi;
    if (end - begin > kLeafSize) {
      int axis;
      (hi - lo).maxCoeff(&axis);
      const int mid = begin + (end - begin) / 2;
      std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                       [&](int a, int b) { return pts_[a][axis] < pts_[b][axis]; });
      const int left = build(begin, mid);
      const int right = build(mid, end);
      nodes_[id].left = left;
      nodes_[id].right = right;
    }
    return id;
  }

  void visit(int id, const Vec3& n, double& best) const {
    const Node& node = nodes_[id];
    if (support(n, node) <= best) return;
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i) best = std::max(best, dot(n, pts_[order_[i]]));
      return;
    }
    // The more promising child first raises `best` sooner and prunes more of the other.
    const bool leftFirst = support(n, nodes_[node.left]) >= support(n, nodes_[node.right]);
    visit(leftFirst ? node.left : node.right, n, best);
    visit(leftFirst ? node.right : node.left, n, best);
  }

  const std::vector<Vec3>& pts_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

bool fullHull(const std::vector<Vec3>& pts, ConvexHull& hull) {
  std::vector<coordT> coords(3 * pts.size());
  for (size_t i = 0; i < pts.size(); ++i)
    for (int k = 0; k < 3; ++k) coords[3 * i + k] = pts[i][k];

  QhullRun run;
  if (!run.run(coords)) return false;
  qhT* qh = run.get();

  struct Face {
    std::array<int, 3> ids;
    Vec3 normal;
  };
  std::vector<Face> faces;
  facetT* facet;
  vertexT *vertex, **vertexp;
  FORALLfacets {
    Face f;
    int k = 0;
    FOREACHvertex_(facet->vertices) {
      if (k < 3) f.ids[k] = qh_pointid(qh, vertex->point);
      ++k;
    }
    if (k != 3) continue;  // 'Qt' output is simplicial; anything else is not a usable face
    f.normal = Vec3(facet->normal[0], facet->normal[1], facet->normal[2]).normalized();
    // qhull's vertex order carries orientation only together with facet->toporient; the winding test
    // against the outward normal is simpler to trust.
    const Vec3 winding = (pts[f.ids[1]] - pts[f.ids[0]]).cross(pts[f.ids[2]] - pts[f.ids[0]]);
    if (winding.dot(f.normal) < 0) std::swap(f.ids[1], f.ids[2]);
    faces.push_back(f);
  }
  if (faces.empty()) return false;

  // Output vertices in input order, faces rotated to start at their smallest index and sorted: the
  // result then does not depend on qhull's internal list order.
  std::vector<int> remap(pts.size(), -1);
  for (const Face& f : faces)
    for (int id : f.ids) remap[id] = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    if (remap[i] >= 0) {
      remap[i] = static_cast<int>(hull.vertices.size());
      hull.vertices.push_back(pts[i]);
    }
  for (Face& f : faces) {
    for (int& id : f.ids) id = remap[id];
    std::rotate(f.ids.begin(), std::min_element(f.ids.begin(), f.ids.end()), f.ids.end());
  }
  std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.ids < b.ids; });

  // The offset is taken over all input points rather than from qhull's facet offset: qhull only
  // promises points within its merge tolerance of the facets, and the contract is n.x <= d for every
  // input point. Triangles of one merged facet share a normal, so each plane is measured once.
  const SupportTree tree(pts);
  std::map<std::array<double, 3>, double> offsets;
  for (const Face& f : faces) {
    const std::array<double, 3> key{f.normal.x(), f.normal.y(), f.normal.z()};
    auto it = offsets.find(key);
    if (it == offsets.end()) {
      const Vec3& n = f.normal;
      const Vec3& a = hull.vertices[f.ids[0]];
      it = offsets.emplace(key, tree.maxDot(n, n.x() * a.x() + n.y() * a.y() + n.z() * a.z())).first;
    }
    hull.faces.push_back(f.ids);
    hull.planes.emplace_back(f.normal.x(), f.normal.y(), f.normal.z(), it->second);
  }
  return true;
}

}  // namespace

ConvexHull convexHull(const std::vector<Vec3>& points) {
  for (size_t i = 0; i < points.size(); ++i)
    if (!points[i].allFinite())
      throw Error("", 0, "", "convexHull: input point " + std::to_string(i) + " is not finite");
  const std::vector<Vec3> pts = uniquePoints(points);
  ConvexHull hull;
  if (pts.size() <= 1) {
    hull.vertices = pts;
    return hull;
  }
  const Spread spread = measureSpread(pts);
  if (spread.lineOffset <= kFlatTolerance * spread.scale) return segmentHull(pts, spread);
  if (spread.planeOffset <= kFlatTolerance * spread.scale) return flatHull(pts, spread);
  if (fullHull(pts, hull)) return hull;
  return flatHull(pts, spread);
}

}  // namespace simplan::geometry
