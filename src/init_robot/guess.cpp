// First guesses of a robot overlay: mirror pairs from joint names, feet from the lowest links, servo
// gains from the gravity load each joint meets standing. See include/simplan/init_robot.hpp.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>
#include <Eigen/Eigenvalues>

#include "simplan/dynamics.hpp"
#include "simplan/init_robot.hpp"

namespace simplan::init {

namespace {

// Splits a name into tokens and the separators between them, so that it can be put back together:
// "leg_left_1" -> leg, _, left, _, 1; "LeftHip" -> Left, Hip (a case change is a boundary).
std::vector<std::string> pieces(const std::string& name) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur), cur.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (c == '_' || c == '-' || c == '.') {
      flush();
      out.emplace_back(1, c);
      continue;
    }
    if (!cur.empty() && std::isupper(static_cast<unsigned char>(c)) &&
        std::islower(static_cast<unsigned char>(cur.back())))
      flush();
    cur += c;
  }
  flush();
  return out;
}

std::string swapToken(const std::string& t) {
  static const std::map<std::string, std::string> whole = {
      {"left", "right"}, {"right", "left"}, {"Left", "Right"}, {"Right", "Left"}, {"LEFT", "RIGHT"},
      {"RIGHT", "LEFT"}, {"l", "r"},         {"r", "l"},         {"L", "R"},         {"R", "L"}};
  if (const auto it = whole.find(t); it != whole.end()) return it->second;
  // LLEG, RARM, LF (ANYmal's left front): a side letter before a capital or a digit.
  if (t.size() >= 2 && (t[0] == 'L' || t[0] == 'R') &&
      (std::isupper(static_cast<unsigned char>(t[1])) || std::isdigit(static_cast<unsigned char>(t[1])))) {
    std::string s = t;
    s[0] = t[0] == 'L' ? 'R' : 'L';
    return s;
  }
  return t;
}

bool sideWord(const std::string& t) {
  static const std::set<std::string> words = {"left", "right", "Left", "Right", "LEFT", "RIGHT"};
  return words.count(t) > 0;
}

}  // namespace

std::string otherSide(const std::string& name) {
  // One token says the side: a whole word (left, Right) if there is one, else the first letter
  // token. In l_hip_r the second "r" is the roll axis, not the side.
  std::vector<std::string> p = pieces(name);
  int at = -1;
  for (size_t i = 0; i < p.size() && at < 0; ++i)
    if (sideWord(p[i])) at = static_cast<int>(i);
  for (size_t i = 0; i < p.size() && at < 0; ++i)
    if (swapToken(p[i]) != p[i]) at = static_cast<int>(i);
  if (at < 0) return "";
  p[at] = swapToken(p[at]);
  std::string out;
  for (const std::string& s : p) out += s;
  return out;
}

namespace {
// +1 for a left name, -1 for a right one, 0 when the name has no side: the token otherSide swaps.
int sideOfName(const std::string& name) {
  const std::string other = otherSide(name);
  if (other.empty()) return 0;
  for (size_t i = 0; i < name.size(); ++i)
    if (name[i] != other[i]) return name[i] == 'l' || name[i] == 'L' ? 1 : -1;
  return 0;
}
}  // namespace

std::vector<MirrorPair> mirrorPairsByName(const Model& model) {
  std::vector<MirrorPair> out;
  std::set<std::string> used;
  for (const Joint& jt : model.joints) {
    if (used.count(jt.name)) continue;
    const std::string other = otherSide(jt.name);
    if (other.empty() || other == jt.name || model.jointIndex(other) < 0 || used.count(other)) continue;
    // Which of the two is the left one: the one whose joint lies at +y at the zero posture.
    used.insert(jt.name);
    used.insert(other);
    out.push_back({jt.name, other});
  }
  // Left first, as its name says.
  for (MirrorPair& p : out)
    if (sideOfName(p.left) < 0) std::swap(p.left, p.right);
  return out;
}

Feet findFeet(const Model& model, double tolerance) {
  Feet f;
  if (model.nvertex() == 0) {
    f.why = "the robot has no contact vertices";
    return f;
  }
  Data d(model);
  forwardKinematics(model, d, model.neutral());
  std::vector<double> lowest(model.frames.size(), INFINITY);
  std::vector<double> side(model.frames.size(), 0);
  double zmin = INFINITY;
  for (int v = 0; v < model.nvertex(); ++v) {
    const Vec3 w = d.oMb[model.vertex_body[v]] * model.vertices[v];
    const int fr = model.vertex_frame[v];
    if (w.z() < lowest[fr]) lowest[fr] = w.z(), side[fr] = w.y();
    zmin = std::min(zmin, w.z());
  }
  std::vector<int> left, right;
  for (size_t fr = 0; fr < model.frames.size(); ++fr) {
    if (!(lowest[fr] <= zmin + tolerance)) continue;
    f.standing.push_back(static_cast<int>(fr));
    // A name that says its side decides; otherwise left is +y of the root.
    const int named = sideOfName(model.frames[fr].name);
    ((named ? named > 0 : side[fr] > 0) ? left : right).push_back(static_cast<int>(fr));
  }
  auto names = [&](const std::vector<int>& v) {
    std::string s;
    for (int fr : v) s += (s.empty() ? "" : ", ") + model.frames[fr].name;
    return s;
  };
  char tol[32];
  std::snprintf(tol, sizeof tol, "%.0f mm", 1000 * tolerance);
  if (left.size() == 1 && right.size() == 1) {
    f.left = left[0];
    f.right = right[0];
    f.why = "the lowest links at the zero posture (within " + std::string(tol) + " of the lowest vertex), one on each side";
  } else {
    f.why = "at the zero posture the links within " + std::string(tol) + " of the lowest vertex are [" + names(left) +
            "] on the left and [" + names(right) + "] on the right; not one on each side";
  }
  return f;
}

ServoGains servoGains(const Model& model, const Feet& feet, const GainOptions& o) {
  const double g = model.gravity.norm();
  Data d(model);
  const VecX q0 = model.neutral();
  const MatX& M = crba(model, d, q0);
  forwardKinematics(model, d, q0);
  const int nb = model.nbody();
  // Subtree mass and first moment, in world coordinates at the zero posture.
  std::vector<double> mass(nb, 0);
  std::vector<Vec3> moment(nb, Vec3::Zero());
  for (int b = nb - 1; b >= 0; --b) {
    mass[b] += model.bodies[b].mass;
    moment[b] += model.bodies[b].mass * (d.oMb[b] * model.bodies[b].com);
    if (b > 0) {
      mass[model.bodies[b].parent] += mass[b];
      moment[model.bodies[b].parent] += moment[b];
    }
  }
  // The chains from the root to each foot, root end first; a body's counterpart is the body at the
  // same depth of the other chain.
  auto chainTo = [&](int fr) {
    std::vector<int> c;
    for (int b = fr >= 0 ? model.frames[fr].body : 0; b > 0; b = model.bodies[b].parent) c.push_back(b);
    std::reverse(c.begin(), c.end());
    return c;
  };
  std::vector<char> leg(nb, 0);
  for (int fr : feet.standing)
    for (int b : chainTo(fr)) leg[b] = 1;
  std::vector<int> counterpart(nb, -1);
  if (feet.left >= 0 && feet.right >= 0) {
    const std::vector<std::vector<int>> chains{chainTo(feet.left), chainTo(feet.right)};
    for (int side = 0; side < 2; ++side)
      for (size_t k = 0; k < chains[side].size(); ++k) {
        const auto& other = chains[1 - side];
        // Below the chains' common start (a shared waist), each body of one leg faces one of the other.
        if (k < other.size() && other[k] != chains[side][k]) counterpart[chains[side][k]] = other[k];
      }
  }

  // The armature to add where the URDF gives none: the servos' own when known, else a floor.
  const auto addedArmature = [&](const Joint& jt) {
    return jt.armature > 0 ? 0.0 : o.armature > 0 ? o.armature : o.armature_per_30kg * mass[0] / 30;
  };
  // The inertia each servo meets when every other joint (and the root) is free to move: the lowest it
  // can meet, so the one its explicit loop must stay stable against. M with the armature to be added.
  MatX Ma = M;
  for (const Joint& jt : model.joints) Ma(jt.v_index, jt.v_index) += addedArmature(jt);
  const MatX Minv = Ma.ldlt().solve(MatX::Identity(Ma.rows(), Ma.cols()));

  std::vector<Gains> out(model.nj());
  for (int j = 0; j < model.nj(); ++j) {
    const Joint& jt = model.joints[j];
    const int b = jt.body;
    Gains& G = out[j];
    G.on_leg = leg[b];
    // The part whose weight the joint holds: standing on both feet, a leg joint carries the robot
    // above both legs' joints at its depth (its half of it, but the other leg may be lifted).
    double m = mass[b];
    Vec3 first = moment[b];
    if (G.on_leg) {
      const int o = counterpart[b];
      m = mass[0] - mass[b] - (o >= 0 ? mass[o] : 0.0);
      first = moment[0] - moment[b] - (o >= 0 ? moment[o] : Vec3::Zero());
    }
    const Vec3 c = m > 0 ? Vec3(first / m) : d.oMj[b].p;
    // A prismatic joint's "per radian" is per 1 cm of sag.
    G.gravity_stiffness = jt.type == JointType::Prismatic ? m * g / 0.01 : m * g * (c - d.oMj[b].p).norm();
    G.armature = addedArmature(jt);
    G.inertia = M(jt.v_index, jt.v_index) + G.armature;
    const double w = 2 * std::numbers::pi * o.min_frequency;
    G.kp = std::max(o.factor * G.gravity_stiffness, G.inertia * w * w);
    // A standing leg's joint also swings the body it carries: damped for its own subtree alone, H1's
    // stand still swayed after 8 s. The carried part as a point mass at its centre (a lower bound).
    if (G.on_leg && jt.type != JointType::Prismatic) {
      const Vec3 r = c - d.oMj[b].p, axis = d.oMj[b].R.col(2);
      G.carried_inertia = m * (r - r.dot(axis) * axis).squaredNorm();
    }
    G.kd_wanted = 2 * o.zeta * std::sqrt(G.kp * (G.inertia + G.carried_inertia));
    G.free_inertia = 1 / Minv(jt.v_index, jt.v_index);
  }
  // The servos are coupled through M, so each joint's own bound (a + 2 b < 4 at its free inertia) is
  // not enough: the loop's modes are the generalized eigenvectors of (dt^2 Kp + 2 dt Kd, M), and the
  // largest eigenvalue must stay below 4 servo_margin. Each kd is held to a fraction c of its own
  // bound, c the largest that keeps the coupled bound (bisection; c = 1 is the joints' own bounds).
  const auto held = [&](double c) {
    std::vector<double> kd(out.size());
    for (size_t j = 0; j < out.size(); ++j) {
      const Gains& G = out[j];
      const double a = G.kp * o.dt * o.dt / G.free_inertia;
      kd[j] = std::min(G.kd_wanted, std::max(0.0, c * (4 - a) * G.free_inertia / (2 * o.dt)));
    }
    return kd;
  };
  const auto largestMode = [&](const std::vector<double>& kd) {
    MatX S = MatX::Zero(Ma.rows(), Ma.cols());
    for (int j = 0; j < model.nj(); ++j) {
      const int v = model.joints[j].v_index;
      S(v, v) = out[j].kp * o.dt * o.dt + 2 * o.dt * kd[j];
    }
    const Eigen::GeneralizedSelfAdjointEigenSolver<MatX> eig(S, Ma, Eigen::EigenvaluesOnly);
    return eig.eigenvalues().maxCoeff();
  };
  const double bound = 4 * o.servo_margin;
  std::vector<double> kd;
  if (largestMode(held(0)) > bound) {
    // kp alone breaks the bound, and no kd can mend it: kd stays as wanted, and servo_mode says so.
    for (const Gains& G : out) kd.push_back(G.kd_wanted);
  } else {
    double lo = 0, hi = 1;
    if (largestMode(held(hi)) <= bound) lo = hi;
    for (int it = 0; it < 30 && hi - lo > 1e-3; ++it) {
      const double c = 0.5 * (lo + hi);
      (largestMode(held(c)) <= bound ? lo : hi) = c;
    }
    kd = held(lo);
  }
  for (size_t j = 0; j < out.size(); ++j) out[j].kd = kd[j];
  ServoGains result;
  result.servo_mode = largestMode(kd);
  result.dt = o.dt;
  result.joints = std::move(out);
  return result;
}

}  // namespace simplan::init
