#include "simplan/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dynamics/tree_pass.hpp"
#include "simplan/error.hpp"

namespace simplan {

std::string SimOptions::validate() const {
  if (!(dt > 0) || !std::isfinite(dt)) return "dt must be positive";
  if (self_collision_every < 0) return "self_collision_every must be >= 0";
  if (!(contact_smoothing >= 0) || !std::isfinite(contact_smoothing)) return "contact_smoothing must be >= 0";
  return "";
}

namespace {

constexpr size_t kMaxPlanes = 16;  // planes seen from a body's frame are kept on the stack
// Vertices whose plane depths are computed together: Model's clusters hold at most this many.
constexpr int kChunk = 16;

// Bodies on the chains from the root to each foot (the root itself excluded), and all below them.
std::vector<char> legBodies(const Model& m) {
  std::vector<char> leg(m.nbody(), 0);
  for (int foot : {m.left_foot, m.right_foot}) {
    if (foot < 0) continue;
    for (int b = m.frames[foot].body; b > 0; b = m.bodies[b].parent) leg[b] = 1;
  }
  for (int b = 1; b < m.nbody(); ++b)
    if (leg[m.bodies[b].parent] && m.bodies[b].parent > 0) leg[b] = 1;
  return leg;
}

}  // namespace

Simulator::Simulator(const Model& model, Environment env, SimOptions options)
    : model_(model), env_(std::move(env)), options_(options) {
  if (const std::string why = options_.validate(); !why.empty()) throw Error("", 0, "simulator options", why);
  if (env_.planes.size() > kMaxPlanes)
    throw Error("", 0, "environment", "at most " + std::to_string(kMaxPlanes) + " planes (use boxes for more surfaces)");
  for (const Plane& p : env_.planes)
    if (std::abs(p.normal.norm() - 1.0) > 1e-9)
      throw Error("", 0, "environment", "plane normal must be a unit vector");

  env_collision_vertex_.assign(model.nvertex(), 0);
  if (!model.env_collision_frames.empty()) {
    std::vector<char> frame_on(model.frames.size(), 0);
    for (int f : model.env_collision_frames) frame_on[f] = 1;
    for (int v = 0; v < model.nvertex(); ++v) env_collision_vertex_[v] = frame_on[model.vertex_frame[v]];
  } else if (model.left_foot >= 0 || model.right_foot >= 0) {
    const std::vector<char> leg = legBodies(model);
    for (int v = 0; v < model.nvertex(); ++v) env_collision_vertex_[v] = !leg[model.vertex_body[v]];
  }
  for (int axis = 0; axis < 3; ++axis) {
    jvertex_axis_[axis].assign(model.nvertex() + kChunk, 0.0);  // planeDepths() reads whole chunks
    for (int v = 0; v < model.nvertex(); ++v) jvertex_axis_[axis][v] = model.jvertices[v][axis];
  }
  // A little slack, so that rounding in the box test never hides a vertex the vertex test would find.
  const auto boxOf = [&](int begin, int end) {
    if (begin == end) return Box{};
    Vec3 lo = model.jvertices[begin], hi = lo;
    for (int v = begin; v < end; ++v) lo = lo.cwiseMin(model.jvertices[v]), hi = hi.cwiseMax(model.jvertices[v]);
    return Box{0.5 * (lo + hi), 0.5 * (hi - lo) + Vec3::Constant(1e-9)};
  };
  for (auto& axis : cluster_box_axis_) axis.assign(model.clusters.size() + 4, 0.0);
  for (size_t c = 0; c < model.clusters.size(); ++c) {
    const Box box = boxOf(model.clusters[c].begin, model.clusters[c].end);
    for (int k = 0; k < 3; ++k) cluster_box_axis_[k][c] = box.center[k], cluster_box_axis_[3 + k][c] = box.half[k];
  }
  for (const Body& body : model.bodies) body_box_.push_back(boxOf(body.vertex_begin, body.vertex_end));
  if (model.left_foot >= 0) foot_body_[0] = model.frames[model.left_foot].body;
  if (model.right_foot >= 0) foot_body_[1] = model.frames[model.right_foot].body;

  Data data(model);
  body_lane_.assign(model.nbody(), Lane{});
  for (size_t k = 0; k < data.lane_schedule.size(); ++k)
    for (int l = 0; l < detail::kLanes; ++l)
      if (data.lane_schedule[k].active[l]) body_lane_[data.lane_schedule[k].body[l]] = {static_cast<int>(k), l};
  forwardKinematics(model, data, model.neutral());
  self_pairs_ = simplan::selfCollisionPairs(model, data.oMb, model.self_collision_ignore);
}

Simulator::~Simulator() = default;

SimData::SimData(const Simulator& sim) : dyn(sim.model()) {
  const Model& m = sim.model();
  q = m.neutral();
  v = VecX::Zero(m.nv);
  anchor.assign(m.nvertex(), Vec3::Zero());
  anchored.assign(m.nvertex(), 0);
  body_touching.assign(m.nbody(), 0);
  cluster_touching.assign(m.clusters.size(), 0);
  fext.assign(m.nbody(), Vec6::Zero());
  damping_dtC.assign(m.nbody(), Mat6::Zero());
  friction.assign(m.nbody(), BodyFriction{});
  tau = VecX::Zero(m.nv);
  extra_diag = VecX::Zero(m.nj());
  servo_implicit.assign(m.nj(), 0);
  sensors.tau = VecX::Zero(m.nv);
}

void reset(const Simulator& sim, SimData& d, const VecX& q, const VecX& v) {
  const Model& m = sim.model();
  if (q.size() != m.nq || v.size() != m.nv) throw Error("", 0, "reset", "q or v has the wrong size");
  d.q = q;
  d.v = v;
  d.time = 0;
  d.steps = 0;
  std::fill(d.anchored.begin(), d.anchored.end(), 0);
  std::fill(d.body_touching.begin(), d.body_touching.end(), 0);
  std::fill(d.cluster_touching.begin(), d.cluster_touching.end(), 0);
  d.sensors.self_collisions = 0;
}

namespace {

constexpr double kFar = std::numeric_limits<double>::infinity();

// Deepest penetration of point x into the environment: depth > 0 inside, with the outward normal.
inline double penetration(const Environment& env, const Vec3& x, Vec3& normal) {
  double best = -kFar;
  for (const Plane& p : env.planes) {
    const double depth = p.offset - p.normal.dot(x);
    if (depth > best) best = depth, normal = p.normal;
  }
  for (const StaticBox& b : env.boxes) {
    const Vec3 xl = b.pose.R.transpose() * (x - b.pose.p);
    const Vec3 slack = b.half_extents - xl.cwiseAbs();  // > 0 on every axis inside
    int axis;
    const double depth = slack.minCoeff(&axis);
    if (depth > best) {
      best = depth;
      Vec3 nl = Vec3::Zero();
      nl[axis] = xl[axis] >= 0 ? 1.0 : -1.0;
      normal = b.pose.R * nl;
    }
  }
  return best;
}

inline bool sphereNearBoxes(const Environment& env, const Vec3& c, double r) {
  for (const StaticBox& b : env.boxes) {
    const Vec3 xl = b.pose.R.transpose() * (c - b.pose.p);
    const Vec3 outside = (xl.cwiseAbs() - b.half_extents).cwiseMax(0.0);
    if (outside.squaredNorm() < r * r) return true;
  }
  return false;
}

// Whether a joint-frame box reaches below one of the planes (pn, po: seen from the joint frame; pa:
// |pn| per axis): the box's lowest point along -n is its centre less |n|.half. Written out per
// axis: it runs for every body and every cluster near the ground, and Eigen's 3-vector dots split
// into a pair and a single.
inline bool boxBelowPlanes(const Simulator::Box& box, const Vec3* pn, const Vec3* pa, const double* po, size_t np) {
  const Vec3 &c = box.center, &h = box.half;
  for (size_t k = 0; k < np; ++k) {
    const Vec3 &n = pn[k], &a = pa[k];
    if (po[k] - (n.x() * c.x() + n.y() * c.y() + n.z() * c.z()) + (a.x() * h.x() + a.y() * h.y() + a.z() * h.z()) > 0)
      return true;
  }
  return false;
}

// Bit j set where cluster c0 + j (j < 4) reaches below one of the planes: boxBelowPlanes() for
// four clusters at once, from Simulator::clusterBoxAxis().
[[gnu::always_inline]] inline unsigned clustersBelowPlanes(const Simulator& sim, int c0, const Vec3* pn, const Vec3* pa,
                                    const double* po, size_t np) {
  using A4 = Eigen::Array4d;
  const auto axis = [&](int k) { return Eigen::Map<const A4>(sim.clusterBoxAxis(k) + c0); };
  const A4 cx = axis(0), cy = axis(1), cz = axis(2), hx = axis(3), hy = axis(4), hz = axis(5);
  A4 reach = A4::Constant(-std::numeric_limits<double>::infinity());
  for (size_t k = 0; k < np; ++k) {
    const Vec3 &n = pn[k], &a = pa[k];
    reach = reach.max(po[k] - (n.x() * cx + n.y() * cy + n.z() * cz) + (a.x() * hx + a.y() * hy + a.z() * hz));
  }
  return unsigned(reach[0] > 0) | unsigned(reach[1] > 0) << 1 | unsigned(reach[2] > 0) << 2 | unsigned(reach[3] > 0) << 3;
}

// sum w x x^T, kept as its six distinct entries.
struct Sym3 {
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  void add(double w, const Vec3& x) {
    const double wx = w * x.x(), wy = w * x.y(), wz = w * x.z();
    xx += wx * x.x(), xy += wx * x.y(), xz += wx * x.z(), yy += wy * x.y(), yz += wy * x.z(), zz += wz * x.z();
  }
  double trace() const { return xx + yy + zz; }
  Mat3 matrix() const {
    Mat3 M;
    M << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return M;
  }
};

using ChunkArray = Eigen::Array<double, kChunk, 1>;

// Deepest penetration below the planes (pn, po: seen from the joint frame) of the kChunk vertices
// at joint-frame coordinates x, y, z; -inf without planes. Whole fixed-size arrays, so that it runs
// as vector arithmetic; the vertex arrays are padded so that it may read past a cluster's end.
inline ChunkArray planeDepths(const double* x, const double* y, const double* z, const Vec3* pn,
                              const double* po, size_t np) {
  const Eigen::Map<const ChunkArray> X(x), Y(y), Z(z);
  ChunkArray depth = ChunkArray::Constant(-kFar);
  for (size_t k = 0; k < np; ++k) depth = depth.max(po[k] - (pn[k].x() * X + pn[k].y() * Y + pn[k].z() * Z));
  return depth;
}

// Smooth: the smoothed contact law of SimOptions::contact_smoothing (stage 2's gradients), which
// also acts on vertices up to kSmoothReach smoothing lengths above a surface.
constexpr double kSmoothReach = 8;  // softplus(-8) = 3e-4 of kp eps: the force there is negligible

inline double softplus(double z) { return z > 30 ? z : std::log1p(std::exp(z)); }
inline double sigmoid(double z) { return 1 / (1 + std::exp(-z)); }

// A world wrench (force; moment about the world origin) in frame `frame`: [force; moment about the
// frame's origin], as the foot sensors report it.
Vec6 wrenchInFrame(const Model& m, const SimData& d, int frame, const Vec3& force, const Vec3& moment) {
  const Frame& fr = m.frames[frame];
  const Pose& X = d.dyn.oMj[fr.body];
  const Mat3 RB = X.R * m.bodies[fr.body].jQ.transpose();  // the body frame shares the joint frame's origin
  const Mat3 R = RB * fr.placement.R;
  const Vec3 p = X.p + RB * fr.placement.p;
  Vec6 w;
  w.head<3>() = R.transpose() * force;
  w.tail<3>() = R.transpose() * (moment - p.cross(force));
  return w;
}

template <bool Smooth>
void contactForces(const Simulator& sim, SimData& d) {
  const Model& m = sim.model();
  const double eps = sim.options().contact_smoothing;
  // The smooth law reaches `lift` above the surfaces: every test below runs on depths raised by it.
  const double lift = Smooth ? kSmoothReach * eps : 0.0;
  const Environment& env = sim.environment();
  const bool drag = sim.options().anchor == AnchorMode::Drag;
  const bool patch = m.contact_law == ContactLaw::Patch;
  const std::vector<char>& env_vertex = sim.envCollisionVertex();
  const double* jx = sim.jvertexAxis(0);
  const double* jy = sim.jvertexAxis(1);
  const double* jz = sim.jvertexAxis(2);
  const std::vector<Simulator::Box>& body_box = sim.bodyBoxes();
  Sensors& s = d.sensors;
  s.touching = s.sticking = s.sliding = s.env_collisions = 0;
  s.contact_force = 0;
  s.env_collision_depth = 0;

  const double dt = sim.options().dt;
  const size_t np = env.planes.size();
  std::array<Vec3, kMaxPlanes> plane_n, plane_a;
  std::array<double, kMaxPlanes> plane_o;
  const Vec3 normal0 = env.planes.empty() ? Vec3::Zero() : env.planes[0].normal;
  // A vertex at x below the surfaces: its depth and outward normal. Against a single plane (flat
  // ground), the rejection test has computed the depth already.
  auto depthAt = [&](const Vec3& x, double plane_depth, bool near_box, Vec3& n) {
    n = normal0;
    return near_box || np > 1 ? penetration(env, x, n) : plane_depth - lift;
  };
  // The depth by which the patch law shares a body's contact: smoothed as the force is.
  auto patchDepth = [&](double depth) { return Smooth ? eps * softplus(depth / eps) : depth; };
  for (int b = 0; b < m.nbody(); ++b) {
    d.fext[b].setZero();
    const Body& body = m.bodies[b];
    if (body.vertex_begin == body.vertex_end) continue;
    const Pose& X = d.dyn.oMj[b];
    // Planes seen from the joint frame turn each box and vertex rejection into one dot product per
    // plane: n.(R v + p) = (R^T n).v + n.p.
    for (size_t k = 0; k < np; ++k) {
      plane_n[k] = X.R.transpose() * env.planes[k].normal;
      plane_a[k] = plane_n[k].cwiseAbs();
      plane_o[k] = env.planes[k].offset - env.planes[k].normal.dot(X.p) + lift;
    }
    if (!boxBelowPlanes(body_box[b], plane_n.data(), plane_a.data(), plane_o.data(), np) &&
        !(!env.boxes.empty() && sphereNearBoxes(env, X * body.jbound_center, body.bound.radius + lift))) {
      if (d.body_touching[b]) {
        std::fill(d.anchored.begin() + body.vertex_begin, d.anchored.begin() + body.vertex_end, 0);
        std::fill(d.cluster_touching.begin() + body.cluster_begin,
                  d.cluster_touching.begin() + body.cluster_end, 0);
        d.body_touching[b] = 0;
      }
      continue;
    }
    const Vec3 w = d.dyn.vel[b].head<3>(), vo = d.dyn.vel[b].tail<3>();
    Vec6& wrench = d.fext[b];
    // The vertices' dampers D_i = a_i I + b_i n n^T, summed into C = sum G_i^T D_i G_i with
    // G_i = [-[x]x, I] (spatial velocity to point velocity): the isotropic parts through moments of
    // the a_i, the normal parts as rank-one terms. C is only read where the body touches, so it is
    // only cleared then.
    double a0 = 0, b0 = 0;
    Vec3 a1 = Vec3::Zero(), b1 = Vec3::Zero(), n0 = Vec3::Zero();
    Sym3 a2, b2;
    Mat6& C = d.damping_dtC[b];
    // What the friction cone check after the solve needs.
    SimData::BodyFriction& fr = d.friction[b];
    fr.fn_x.setZero();
    fr.mu_fn = fr.fn = fr.a0 = 0;
    fr.one_normal = true;
    fr.have_normal = false;
    bool any = false;
    unsigned near4 = 0;
    // The patch law shares the body's contact among its vertices by depth, so it needs the sum of
    // their depths (smoothed as the force is) before any force: the same tests as the loop below.
    double patch_sum = 0;
    ContactParams share;  // a vertex's share of its group's patch
    if (patch) {
      for (int ci = body.cluster_begin; ci < body.cluster_end; ++ci) {
        const VertexCluster& cl = m.clusters[ci];
        const bool near_box = !env.boxes.empty() && sphereNearBoxes(env, X * cl.jcenter, cl.radius + lift);
        for (int c0 = cl.begin; c0 < cl.end; c0 += kChunk) {
          const int n_chunk = std::min(kChunk, cl.end - c0);
          const ChunkArray plane_depth = near_box ? ChunkArray::Constant(kFar)
                                                  : planeDepths(jx + c0, jy + c0, jz + c0, plane_n.data(), plane_o.data(), np);
          if (!(plane_depth.maxCoeff() > 0)) continue;
          for (int k = 0; k < n_chunk; ++k) {
            if (!(plane_depth[k] > 0)) continue;
            Vec3 n;
            const double depth = depthAt(X * m.jvertices[c0 + k], plane_depth[k], near_box, n);
            if (depth > -lift) patch_sum += patchDepth(depth);
          }
        }
      }
    }
    for (int ci = body.cluster_begin; ci < body.cluster_end; ++ci) {
      const VertexCluster& cl = m.clusters[ci];
      const int j = (ci - body.cluster_begin) & 3;
      if (j == 0) near4 = clustersBelowPlanes(sim, ci, plane_n.data(), plane_a.data(), plane_o.data(), np);
      const bool near_plane = near4 >> j & 1;
      const bool near_box = !env.boxes.empty() && sphereNearBoxes(env, X * cl.jcenter, cl.radius + lift);
      if (!near_plane && !near_box) {
        if (d.cluster_touching[ci]) {
          std::fill(d.anchored.begin() + cl.begin, d.anchored.begin() + cl.end, 0);
          d.cluster_touching[ci] = 0;
        }
        continue;
      }
      bool cluster_any = false;
      for (int c0 = cl.begin; c0 < cl.end; c0 += kChunk) {
        const int n_chunk = std::min(kChunk, cl.end - c0);
        // Near a box every vertex takes the world-frame test.
        const ChunkArray plane_depth = near_box ? ChunkArray::Constant(kFar)
                                                : planeDepths(jx + c0, jy + c0, jz + c0, plane_n.data(), plane_o.data(), np);
        // Most chunks near a surface have no vertex below it. Only a cluster that touched last step
        // has anchors to forget. (The entries past n_chunk belong to other vertices: at worst the
        // chunk takes the loop below for nothing.)
        if (!(plane_depth.maxCoeff() > 0)) {
          if (d.cluster_touching[ci]) std::fill(d.anchored.begin() + c0, d.anchored.begin() + c0 + n_chunk, 0);
          continue;
        }
        for (int k = 0; k < n_chunk; ++k) {
          const int i = c0 + k;
          if (!(plane_depth[k] > 0)) {
            d.anchored[i] = 0;
            continue;
          }
          const Vec3 x = X * m.jvertices[i];
          Vec3 n;
          const double depth = depthAt(x, plane_depth[k], near_box, n);
          if (depth <= -lift) {
            d.anchored[i] = 0;
            continue;
          }
          if (!any) {
            any = true;
            C.setZero();
          }
          cluster_any = true;
          const ContactParams* group_cp = &m.contact_groups[m.vertex_group[i]].params;
          if (patch) {
            const double wgt = patchDepth(depth) / patch_sum;
            share = *group_cp;
            share.kp *= wgt, share.kd *= wgt, share.kp_h *= wgt, share.kd_h *= wgt;
            group_cp = &share;
          }
          const ContactParams& cp = *group_cp;
          const Vec3 vel = vo + w.cross(x);
          const double vn = n.dot(vel);
          if constexpr (Smooth) {
            // Softplus penetration and force (never pulling), the damper gated by a sigmoid of the
            // depth, a smooth friction cap, and the anchor dragged continuously so that the spring
            // carries the capped force: smooth in the state, and the exact law as eps -> 0 (with
            // AnchorMode::Drag; a smoothed reset blends chaotically and breaks symmetry at small eps).
            // fn = gate(d) s softplus((kp eps softplus(d / eps) - kd vn) / s), s = kp eps: the exact
            // max(0, kp d - kd vn) smoothed, and gone where the gate is (well above the surface).
            const double zd = depth / eps, gate = sigmoid(zd);
            const double fscale = std::max(cp.kp * eps, 1e-12);
            const double fraw = cp.kp * eps * softplus(zd) - cp.kd * vn;
            const double fn = gate * fscale * softplus(fraw / fscale), dfn = sigmoid(fraw / fscale);
            if (depth > 0) ++s.touching, s.env_collisions += env_vertex[i];
            if (env_vertex[i]) s.env_collision_depth += eps * softplus(zd);
            if (!d.anchored[i]) {
              d.anchor[i] = x;
              d.anchored[i] = 1;
            }
            Vec3 stretch = x - d.anchor[i];
            stretch -= n.dot(stretch) * n;
            const Vec3 ft_raw = -cp.kp_h * stretch - cp.kd_h * (vel - vn * n);
            const double cap = cp.mu * fn, mag = ft_raw.norm();
            Vec3 ft = Vec3::Zero();
            double a = 0;
            if (cap > 1e-12 && mag > 0) {
              // |ft| = cap smin(x, 1) with x = |ft_raw| / cap, smin(x, 1) = x - delta softplus((x - 1) / delta):
              // min(x, 1) smoothed over an anchor stretch of eps (delta = eps kp_h / cap).
              const double x = mag / cap, delta = std::max(eps * cp.kp_h / cap, 1e-9);
              const double slip = sigmoid((x - 1) / delta);
              ft = ft_raw * (cap * (x - delta * softplus((x - 1) / delta)) / mag);
              a = cp.kd_h * (1 - slip);  // d|ft|/d|ft_raw| times the damper
              if (depth > 0) ++(slip > 0.5 ? s.sliding : s.sticking);
            }
            // The anchor follows only when the spring alone exceeds the cap, so that a sticking vertex
            // keeps its anchor (as in the exact law) instead of letting the damper walk it.
            if (cp.kp_h > 0 && cap > 1e-12) {
              const Vec3 spring = -cp.kp_h * stretch;
              const double ms = spring.norm();
              if (ms > 0) {
                const double xs = ms / cap, delta = std::max(eps * cp.kp_h / cap, 1e-9);
                d.anchor[i] = x + spring * (cap * (xs - delta * softplus((xs - 1) / delta)) / ms) / cp.kp_h;
              }
            } else {
              d.anchor[i] = x;
            }
            const Vec3 f = fn * n + ft;
            if (!fr.have_normal) fr.normal = n, fr.have_normal = true;
            else if (n != fr.normal) fr.one_normal = false;
            fr.fn_x += fn * x;
            fr.mu_fn += cp.mu * fn;
            fr.fn += fn;
            const double bn = cp.kd * gate * dfn - a;  // the normal damper beyond the isotropic a
            if (a != 0) {
              a0 += a;
              a1 += a * x;
              a2.add(a, x);
            }
            if (bn != 0) {
              Vec6 g;
              g.head<3>() = x.cross(n);
              g.tail<3>() = n;
              C.noalias() += (bn * g) * g.transpose();
            }
            wrench.head<3>() += x.cross(f);
            wrench.tail<3>() += f;
            continue;
          }
          ++s.touching;
          s.env_collisions += env_vertex[i];
          if (env_vertex[i]) s.env_collision_depth += depth;
          const double fn = std::max(0.0, cp.kp * depth - cp.kd * vn);  // never pulls
          Vec3 f = fn * n;
          if (!fr.have_normal) fr.normal = n, fr.have_normal = true;
          else if (n != fr.normal) fr.one_normal = false;
          double a = 0, bn = fn > 0 ? cp.kd : 0.0;
          if (!d.anchored[i]) {
            // First step below the surface: the anchor is where the vertex touched, and its damper
            // already rubs (a landing's friction impulse is taken in the step that takes its normal one).
            d.anchor[i] = x;
            d.anchored[i] = 1;
          }
          if (fn > 0) {
            Vec3 stretch = x - d.anchor[i];
            stretch -= n.dot(stretch) * n;
            const Vec3 vt = vel - vn * n;
            Vec3 ft = -cp.kp_h * stretch - cp.kd_h * vt;
            // Squared magnitudes: a sticking vertex, the common case, needs no square root.
            const double cap = cp.mu * fn, mag2 = ft.squaredNorm();
            if (mag2 > cap * cap) {
              ft *= cap / std::sqrt(mag2);
              ++s.sliding;
              if (drag && cp.kp_h > 0)
                d.anchor[i] = x + ft / cp.kp_h;  // spring force at the anchor equals the cap
              else
                d.anchor[i] = x;
            } else {
              ++s.sticking;
              a = cp.kd_h;
              bn = cp.kd - cp.kd_h;
            }
            f += ft;
            fr.fn_x += fn * x;
            fr.mu_fn += cp.mu * fn;
            fr.fn += fn;
          } else {
            d.anchor[i] = x;  // leaving: no normal force, so no friction either
          }
          if (a != 0) {
            a0 += a;
            a1 += a * x;
            a2.add(a, x);
          }
          if (bn != 0) {
            if (b0 == 0 || n == n0) {
              // Same surface normal as the body's first vertex (a plane): moments suffice.
              n0 = n;
              b0 += bn;
              b1 += bn * x;
              b2.add(bn, x);
            } else {
              Vec6 g;
              g.head<3>() = x.cross(n);
              g.tail<3>() = n;
              C.noalias() += (bn * g) * g.transpose();
            }
          }
          wrench.head<3>() += x.cross(f);
          wrench.tail<3>() += f;
        }
      }
      d.cluster_touching[ci] = cluster_any;
    }
    d.body_touching[b] = any;
    if (!any) continue;
    s.contact_force += wrench.tail<3>().norm();
    if (b0 != 0) {
      // sum b g g^T with g = [x x n0; n0] = [-N x; n0], N = [n0]x.
      const Mat3 N = skew(n0);
      const Vec3 Nb1 = N * b1;
      C.topLeftCorner<3, 3>() += N * b2.matrix() * N.transpose();
      C.topRightCorner<3, 3>() -= Nb1 * n0.transpose();
      C.bottomLeftCorner<3, 3>() -= n0 * Nb1.transpose();
      C.bottomRightCorner<3, 3>() += b0 * (n0 * n0.transpose());
    }
    if (a0 != 0) {
      C.topLeftCorner<3, 3>() += a2.trace() * Mat3::Identity() - a2.matrix();
      const Mat3 A1 = skew(a1);
      C.topRightCorner<3, 3>() += A1;
      C.bottomLeftCorner<3, 3>() -= A1;
      C.bottomRightCorner<3, 3>().diagonal().array() += a0;
      fr.a0 = a0, fr.a1 = a1, fr.a2 = {a2.xx, a2.xy, a2.xz, a2.yy, a2.yz, a2.zz};
    }
    C *= dt;
  }
}

// dt times the tangential part of a body's isotropic contact dampers, sum a_i (I - n n^T) per vertex
// mapped to spatial velocity: the part of SimData::damping_dtC that the friction cone check takes out.
Mat6 tangentialDamping(const SimData::BodyFriction& fr, double dt) {
  if (fr.a0 == 0) return Mat6::Zero();  // no damper rubbed this step (a1 and a2 are then last step's)
  Sym3 a2;
  a2.xx = fr.a2[0], a2.xy = fr.a2[1], a2.xz = fr.a2[2], a2.yy = fr.a2[3], a2.yz = fr.a2[4], a2.zz = fr.a2[5];
  Mat6 T;
  const Mat3 A1 = skew(fr.a1), N = skew(fr.normal);
  const Vec3 Na1 = N * fr.a1, n = fr.normal;
  T.topLeftCorner<3, 3>() = a2.trace() * Mat3::Identity() - a2.matrix() - N * a2.matrix() * N.transpose();
  T.topRightCorner<3, 3>() = A1 + Na1 * n.transpose();
  T.bottomLeftCorner<3, 3>() = -A1 + n * Na1.transpose();
  T.bottomRightCorner<3, 3>() = fr.a0 * (Mat3::Identity() - n * n.transpose());
  return dt * T;
}

}  // namespace

void step(const Simulator& sim, SimData& d, const VecX& q_desired) {
  const Model& m = sim.model();
  const double dt = sim.options().dt;
  Data& dyn = d.dyn;

  detail::velocityKinematics(m, dyn, d.q, d.v);
  if (sim.options().contact_smoothing > 0) contactForces<true>(sim, d);
  else contactForces<false>(sim, d);

  // PD servos; implicit in the new velocity unless the torque saturates.
  Sensors& s = d.sensors;
  s.clamped = 0;
  d.tau.setZero();
  const bool implicit = sim.options().implicit_pd;
  const bool smooth = sim.options().contact_smoothing > 0;
  for (int j = 0; j < m.nj(); ++j) {
    const Joint& jt = m.joints[j];
    double target = q_desired[j];
    if (jt.mimic_of >= 0) target = jt.mimic_multiplier * q_desired[jt.mimic_of] + jt.mimic_offset;
    const double qj = d.q[jt.q_index], vj = d.v[jt.v_index];
    const double kd = implicit ? jt.kd + dt * jt.kp : jt.kd;
    double servo = jt.kp * (target - qj) - kd * vj;
    double diag = implicit ? dt * kd : 0.0;
    if (smooth && std::isfinite(jt.effort_limit)) {
      // The effort clamp as a smooth minimum of |servo| and the limit over a band of the limit that
      // shrinks with the contact smoothing (5% at 2 mm), so that the whole law tends to the exact one;
      // its slope scales the implicit term as the clamp's 0 or 1 does below.
      const double lim = jt.effort_limit, a = std::abs(servo);
      const double band = lim * std::min(0.05, 25.0 * sim.options().contact_smoothing);
      const double slope = 1 - sigmoid((a - lim) / band);
      servo = std::copysign(a - band * softplus((a - lim) / band), servo);
      diag *= slope;
      if (slope < 0.5) ++s.clamped;
    } else if (std::abs(servo) > jt.effort_limit) {
      servo = std::copysign(jt.effort_limit, servo);
      diag = 0.0;
      ++s.clamped;
    }
    d.servo_implicit[j] = diag > 0;
    double stop = 0;
    if (jt.limit_kp > 0 || jt.limit_kd > 0) {
      // The hard stop, implicit like the servo and never clamped: it pushes back into the range and,
      // under the exact law, never pulls. Smoothed over the contact smoothing length (read as rad).
      const double below = jt.lower - qj, above = qj - jt.upper;
      const bool low = below > above;
      const double depth = low ? below : above, side = low ? 1.0 : -1.0;
      const double eps = sim.options().contact_smoothing;
      const double gate = smooth ? (depth > -kSmoothReach * eps ? sigmoid(depth / eps) : 0.0) : (depth > 0 ? 1.0 : 0.0);
      if (gate > 0) {
        const double kd_stop = implicit ? jt.limit_kd + dt * jt.limit_kp : jt.limit_kd;
        const double spring = jt.limit_kp * (smooth ? eps * softplus(depth / eps) : depth);
        stop = side * spring - gate * kd_stop * vj;
        if (!smooth && side * stop < 0) stop = 0;  // leaving the stop faster than its spring returns
        else if (implicit) diag += gate * dt * kd_stop;
      }
    }
    d.tau[jt.v_index] = servo + stop - jt.damping * vj;
    if (implicit) diag += dt * jt.damping;
    d.extra_diag[j] = diag;
    s.tau[jt.v_index] = servo;  // corrected below by the implicit part
  }

  // The contact forces are zero off the touching bodies, so they travel with the dampers.
  const detail::ImplicitBodyDamping contact{d.damping_dtC.data(), d.body_touching.data(), d.fext.data()};
  const VecX& qdd = detail::abaAfterKinematics(m, dyn, d.v, d.tau, nullptr, d.extra_diag.data(), &contact);

  // A body's true spatial acceleration from the solve (the lanes carry the gravity offset (0, -g)).
  const auto accelerationOf = [&](int b) {
    const Simulator::Lane& where = sim.bodyLane(b);
    Vec6 acc = dyn.acc[0];
    if (where.slot >= 0)
      for (int i = 0; i < 6; ++i) acc[i] = dyn.lane_slots[where.slot].acc[i][where.lane];
    acc.tail<3>() += m.gravity;
    return acc;
  };
  // The friction cone on the force applied. Each vertex's cap mu f_n takes its explicit normal force,
  // which the implicit normal damper can cancel within the step: at touchdown the friction applied
  // was then many times mu times the normal force applied. A body whose applied friction passes
  // mu_eff times its applied normal force (one surface normal) gets that friction scaled onto the cone
  // as an explicit force in place of its tangential dampers, and the step is solved again. Under the
  // smoothed law too, so that it still tends to the exact one; there the check is a switch, met at
  // touchdowns.
  bool resolve = false;
  for (int b = 0; b < m.nbody(); ++b) {
    const SimData::BodyFriction& fr = d.friction[b];
    if (!d.body_touching[b] || !fr.one_normal || fr.fn <= 0) continue;
    const Vec6 acc = accelerationOf(b);
    const Vec3 f = d.fext[b].tail<3>() - d.damping_dtC[b].bottomRows<3>() * acc;
    const double normal = fr.normal.dot(f);
    const double cap = normal > 0 ? fr.mu_fn / fr.fn * normal : 0.0;
    const double rub = (f - normal * fr.normal).norm();
    // A tenth over is left alone: a rocking or sliding body passes the cone by the normal dampers'
    // share of a step, a few percent, and a switch taken there every step parts the smoothed law's
    // rollouts from the exact law's. The touchdowns it is for pass it many times over.
    if (rub <= cap * 1.1) continue;
    // The friction applied (explicit and implicit) scaled onto the cone, now explicit: it was more
    // than the cap could give, so the cap alone does not reverse the slip within the step.
    Vec6 friction = d.fext[b];
    friction.head<3>() -= fr.fn_x.cross(fr.normal);
    friction.tail<3>() -= fr.fn * fr.normal;
    const Mat6 T = tangentialDamping(fr, dt);
    d.fext[b] += (cap / rub) * (friction - T * acc) - friction;
    d.damping_dtC[b] -= T;
    resolve = true;
  }
  if (resolve) detail::abaAfterKinematics(m, dyn, d.v, d.tau, nullptr, d.extra_diag.data(), &contact);  // into qdd

  // Sensors of this step's state. A touching foot's implicit dampers add -dt C acc to the explicit
  // contact force; without it a touchdown reads the explicit kd v_n of every vertex, which no step
  // applies (the implicit solve caps it near the momentum the foot brings), and a plan is stopped
  // at a foot wrench limit by a force that never acted.
  for (int side = 0; side < 2; ++side) {
    const int b = sim.footBody(side), frame = side == 0 ? m.left_foot : m.right_foot;
    if (frame < 0) continue;
    // [moment about the world origin; force]
    const Vec6 f = b >= 0 && d.body_touching[b] ? Vec6(d.fext[b] - d.damping_dtC[b] * accelerationOf(b)) : Vec6::Zero();
    d.sensors.foot_wrench[side] = wrenchInFrame(m, d, frame, f.tail<3>(), f.head<3>());
  }
  if (implicit)
    for (int j = 0; j < m.nj(); ++j) {
      const Joint& jt = m.joints[j];
      if (d.servo_implicit[j]) s.tau[jt.v_index] -= dt * (jt.kd + dt * jt.kp) * qdd[jt.v_index];
    }
  if (m.floating_base) {
    const Pose& root = dyn.oMj[0];
    s.root_position = root.p;
    s.root_rotation = rotationVector(Eigen::Quaterniond(d.q[6], d.q[3], d.q[4], d.q[5]));  // q: (x, y, z, w)
    const Vec3 vl = d.v.head<3>(), w = d.v.segment<3>(3);
    s.imu_gyro = w;
    s.imu_accel = qdd.head<3>() + w.cross(vl) - root.R.transpose() * m.gravity;
  }

  const int every = sim.options().self_collision_every;
  if (every > 0 && d.steps % every == 0) {
    detail::bodyFrames(m, dyn);
    s.self_collisions = countSelfCollisions(m, dyn.oMb, sim.selfCollisionPairs());
  }

  // Semi-implicit Euler: the new velocity moves the configuration.
  d.v += dt * qdd;
  integrate(m, d.q, d.v, dt, d.q);
  d.time += dt;
  ++d.steps;
}

double groundedRootHeight(const Model& model, const VecX& q) {
  Data data(model);
  VecX q0 = q;
  if (model.floating_base) q0.head<3>().setZero();
  forwardKinematics(model, data, q0);
  double zmin = kFar;
  for (int i = 0; i < model.nvertex(); ++i)
    zmin = std::min(zmin, (data.oMb[model.vertex_body[i]] * model.vertices[i]).z());
  return model.nvertex() ? -zmin : 0.0;
}

VecX configurationOnGround(const Model& model, const VecX& joints, double pitch, double clearance) {
  if (joints.size() != model.nj()) throw Error("", 0, "posture", "needs one value per moving joint");
  VecX q = model.neutral();
  q.tail(model.nj()) = joints;
  if (model.floating_base) {
    q.segment<4>(3) = Eigen::Quaterniond(Eigen::AngleAxisd(pitch, Vec3::UnitY())).coeffs();
    q[2] = groundedRootHeight(model, q) + clearance;
  }
  return q;
}

}  // namespace simplan
