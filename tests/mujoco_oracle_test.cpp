// simplan's forward dynamics against MuJoCo 2.2.2 as an independent oracle.
//
// Two MuJoCo models per robot (see oracle/urdf_for_mujoco.hpp):
//  - the merged URDF (fixed links merged and inertias diagonalized in double precision by our own
//    preprocessor): MuJoCo then represents the robot to about 1e-15 and the accelerations must agree
//    to 1e-6 relative (they agree far better; the margin is for platforms, not for bugs);
//  - the original URDF, which MuJoCo fuses and diagonalizes itself with its iterative eigen solver
//    (up to ~5e-5 relative error in accelerations per shared/docs/dependencies.md): 1e-3 relative.
//
// Errors are per entry, relative to max(|MuJoCo value|, 1): the states mix gravity (9.81 m/s^2) and
// velocity-product terms of a few rad/s squared, so accelerations are made of terms of order 1 to 100
// and an entry much smaller than 1 is the result of cancellation; its rounding error scales with the
// terms, not with the entry. A floor of 1 m/s^2 (rad/s^2) measures those entries against that scale
// while every larger entry, up to the 1e4..1e7 rad/s^2 of tiny finger joints, is judged relative to
// its own size (per joint).
//
// Coordinates: simplan's base velocity is the root-frame linear velocity of the root origin and the
// root-frame angular velocity; MuJoCo's free joint has the world-frame linear velocity and the
// body-frame angular velocity. So qvel_lin = R v_lin, qacc_lin = R (dv_lin + w x v_lin), and the root
// wrench maps to qfrc_applied = [R f; n].
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>

#include "oracle/urdf_for_mujoco.hpp"
#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"
#include "simplan/robot_loader.hpp"
#include "test_util.hpp"

namespace simplan {
namespace {

constexpr int kStates = 20;
constexpr double kFloor = 1.0;
constexpr double kStrictTol = 1e-6;
constexpr double kOriginalTol = 1e-3;

struct RobotSpec {
  std::string label;
  // A URDF under shared/robots (relative), or empty for a bundled robot.
  std::string shared_urdf;
  std::map<std::string, std::string> packages;  // NAME -> folder relative to shared/robots
  std::string bundled;                          // a bundled robot's name
  std::string test_urdf = {};                   // or a URDF under tests/data
};

const RobotSpec kTalos{"TALOS reduced", "talos/urdf/talos_reduced.urdf", {{"talos_data", "talos"}}, ""};
const RobotSpec kAtlas{"Atlas convex hull", "atlas/atlas/atlas_convex_hull.urdf", {{"drake_models", "atlas"}}, ""};
const RobotSpec kH1{"Unitree H1",
                    "unitree_h1/robots/h1_description/urdf/h1.urdf",
                    {{"h1_description", "unitree_h1/robots/h1_description"}},
                    ""};
const RobotSpec kG1{"Unitree G1 29dof", "unitree_g1/robots/g1_description/g1_29dof_rev_1_0.urdf", {}, ""};
const RobotSpec kHumanoid32{"humanoid32", "", {}, "humanoid32"};
const RobotSpec kBiped12{"biped12", "", {}, "biped12"};
const RobotSpec kHumanoid33{"humanoid33", "", {}, "humanoid33"};
// Prismatic joints inside chains, branch points of two and four children, a root with one child:
// every way the lanes of the kinematics and ABA (src/dynamics/lanes.hpp) link a body to its parent.
const RobotSpec kBranchy{"branchy_tree", "", {}, "", "branchy_tree.urdf"};

// simplan models are loaded once per (robot, base) for all tests: collision meshes take a while.
struct Loaded {
  std::shared_ptr<const Model> model;
  std::string skip;  // why the robot is not available
};

Loaded loadSimplan(const RobotSpec& r, bool fixed_base) {
  static std::map<std::pair<std::string, bool>, Loaded> cache;
  const auto key = std::make_pair(r.label, fixed_base);
  if (auto it = cache.find(key); it != cache.end()) return it->second;
  Loaded out;
  LoadOptions opt;
  if (fixed_base) opt.fixed_base = true;
  std::string spec;
  if (!r.bundled.empty()) {
    spec = r.bundled;
  } else if (!r.test_urdf.empty()) {
    spec = std::string(SIMPLAN_SOURCE_DIR) + "/tests/data/" + r.test_urdf;
  } else {
    const std::string dir = test::sharedRobotsDir();
    if (dir.empty()) {
      out.skip = "shared/robots not found beside the project";
      return cache[key] = out;
    }
    spec = dir + "/" + r.shared_urdf;
    for (const auto& [name, rel] : r.packages) opt.package_paths[name] = dir + "/" + rel;
  }
  try {
    out.model = std::make_shared<const Model>(loadRobot(spec, opt));
  } catch (const Error& e) {
    if (!r.bundled.empty() && std::string(e.what()).find("no bundled robot") != std::string::npos)
      out.skip = std::string("bundled robot not generated yet: ") + e.what();
    else
      throw;
  }
  return cache[key] = out;
}

// A MuJoCo model and data, set up to compute what aba() computes.
struct MjOracle {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int free_q = -1, free_v = -1;  // addresses of the free joint
  std::vector<int> qadr, vadr;   // per simplan joint
  std::string warnings;
  ~MjOracle() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

// Loads `xml` into MuJoCo and maps simplan's joints onto it. Returns an error text, or "".
std::string setUpOracle(const Model& model, const std::string& xml, MjOracle& o) {
  std::string err;
  o.m = oracle::loadMujocoFromString(xml, &err, &o.warnings);
  if (!o.m) return "MuJoCo did not load the model: " + err;
  mjModel* m = o.m;
  // No contact, limits, friction loss, passive (damping, springs) or actuators: aba() has none.
  m->opt.disableflags |= mjDSBL_CONTACT | mjDSBL_LIMIT | mjDSBL_FRICTIONLOSS | mjDSBL_PASSIVE |
                         mjDSBL_EQUALITY | mjDSBL_ACTUATION;
  for (int i = 0; i < 3; ++i) m->opt.gravity[i] = model.gravity[i];
  for (int i = 0; i < m->nv; ++i) {
    m->dof_damping[i] = 0;
    m->dof_frictionloss[i] = 0;
    m->dof_armature[i] = 0;
  }
  if (m->nv != model.nv) return "MuJoCo has nv = " + std::to_string(m->nv) + ", simplan " + std::to_string(model.nv);
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_FREE) continue;
    if (!model.floating_base || o.free_q >= 0) return "unexpected free joint in MuJoCo";
    o.free_q = m->jnt_qposadr[j];
    o.free_v = m->jnt_dofadr[j];
  }
  if (model.floating_base && o.free_q < 0) return "MuJoCo made no free joint";
  for (const Joint& jt : model.joints) {
    const int id = mj_name2id(m, mjOBJ_JOINT, jt.name.c_str());
    if (id < 0) return "MuJoCo has no joint '" + jt.name + "'";
    const int want = jt.type == JointType::Prismatic ? mjJNT_SLIDE : mjJNT_HINGE;
    if (m->jnt_type[id] != want) return "joint '" + jt.name + "' has another type in MuJoCo";
    o.qadr.push_back(m->jnt_qposadr[id]);
    o.vadr.push_back(m->jnt_dofadr[id]);
    m->dof_armature[m->jnt_dofadr[id]] = jt.armature;
  }
  o.d = mj_makeData(m);
  return "";
}

std::string entryName(const Model& model, int i) {
  if (model.floating_base && i < 6) {
    static const char* names[] = {"base vx", "base vy", "base vz", "base wx", "base wy", "base wz"};
    return names[i];
  }
  return model.joints[i - model.nbase_v].name;
}

// The worst relative error over many entries, and where it was.
struct Comparison {
  double max_rel = 0;
  std::string worst;

  // err = |got - expect| / scale
  void add(double got, double expect, double scale, const std::string& where) {
    double e = std::abs(got - expect) / scale;
    if (std::isnan(e)) e = INFINITY;
    if (worst.empty() || e > max_rel) {
      max_rel = e;
      std::ostringstream w;
      w << std::setprecision(17) << where << ": simplan " << got << ", MuJoCo " << expect;
      worst = w.str();
    }
  }
};

// Maps simplan's v index to MuJoCo's dof address.
std::vector<int> dofMap(const Model& model, const MjOracle& o) {
  std::vector<int> map(model.nv);
  for (int i = 0; i < model.nbase_v; ++i) map[i] = o.free_v + i;
  for (int j = 0; j < model.nj(); ++j) map[model.joints[j].v_index] = o.vadr[j];
  return map;
}

// Writes (q, v) into MuJoCo's qpos/qvel and resets everything else; returns the root rotation.
Mat3 setState(const Model& model, const MjOracle& o, const VecX& q, const VecX& v) {
  mj_resetData(o.m, o.d);
  mjData* d = o.d;
  Mat3 R = Mat3::Identity();
  if (model.floating_base) {
    R = Eigen::Quaterniond(q[6], q[3], q[4], q[5]).normalized().toRotationMatrix();
    const Vec3 v_world = R * v.head<3>();
    for (int i = 0; i < 3; ++i) {
      d->qpos[o.free_q + i] = q[i];
      d->qvel[o.free_v + i] = v_world[i];
      d->qvel[o.free_v + 3 + i] = v[3 + i];
    }
    d->qpos[o.free_q + 3] = q[6];  // MuJoCo: w x y z
    d->qpos[o.free_q + 4] = q[3];
    d->qpos[o.free_q + 5] = q[4];
    d->qpos[o.free_q + 6] = q[5];
  }
  for (int j = 0; j < model.nj(); ++j) {
    d->qpos[o.qadr[j]] = q[model.joints[j].q_index];
    d->qvel[o.vadr[j]] = v[model.joints[j].v_index];
  }
  return R;
}

// A generalized force in simplan's coordinates (root-frame wrench) in MuJoCo's (world force,
// body-frame moment), and back.
void forceToMujoco(const Model& model, const Mat3& R, const VecX& tau, const std::vector<int>& map, mjtNum* out) {
  for (int i = 0; i < model.nv; ++i) out[map[i]] = tau[i];
  if (model.floating_base) {
    const Vec3 f = R * tau.head<3>();
    for (int i = 0; i < 3; ++i) out[map[i]] = f[i];
  }
}

std::string checkWarnings(const mjData* d) {
  for (int w = 0; w < mjNWARNING; ++w)
    if (d->warning[w].number > 0) return "MuJoCo raised warning " + std::to_string(w);
  return "";
}

// Per entry: |simplan - MuJoCo| / max(|MuJoCo|, kFloor) over kStates random states.
// `offset` moves every root position by that much (world frame).
Comparison compareAba(const Model& model, const MjOracle& o, unsigned seed, const Vec3& offset = Vec3::Zero()) {
  Comparison c;
  Data data(model);
  const std::vector<int> map = dofMap(model, o);
  std::mt19937 rng(seed);
  for (int s = 0; s < kStates; ++s) {
    test::State st = test::randomState(model, rng);
    if (model.floating_base) st.q.head<3>() += offset;
    VecX got = aba(model, data, st.q, st.v, st.tau);
    const Mat3 R = setState(model, o, st.q, st.v);
    forceToMujoco(model, R, st.tau, map, o.d->qfrc_applied);
    mj_forward(o.m, o.d);
    const std::string warn = checkWarnings(o.d);
    EXPECT_TRUE(warn.empty()) << warn << " in mj_forward, state " << s;
    if (model.floating_base) got.head<3>() = R * (got.head<3>() + st.v.segment<3>(3).cross(st.v.head<3>()));
    for (int i = 0; i < model.nv; ++i) {
      const double expect = o.d->qacc[map[i]];
      c.add(got[i], expect, std::max(std::abs(expect), kFloor), entryName(model, i) + " in state " + std::to_string(s));
    }
  }
  return c;
}

// rnea(q, v, a) against mj_inverse: M a + h in simplan's coordinates is T^T (M_mj a_mj + h_mj) with
// T = diag(R, I, I) and a_mj = T a + [R (w x v_lin); 0]. Per entry relative to max(|tau|, kFloor).
Comparison compareRnea(const Model& model, const MjOracle& o, unsigned seed) {
  Comparison c;
  Data data(model);
  const std::vector<int> map = dofMap(model, o);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int s = 0; s < kStates; ++s) {
    const test::State st = test::randomState(model, rng);
    VecX a(model.nv);
    for (int i = 0; i < model.nv; ++i) a[i] = 5.0 * u(rng);
    const VecX& got = rnea(model, data, st.q, st.v, a);
    const Mat3 R = setState(model, o, st.q, st.v);
    VecX a_mj = a;
    if (model.floating_base) a_mj.head<3>() = R * (a.head<3>() + st.v.segment<3>(3).cross(st.v.head<3>()));
    for (int i = 0; i < model.nv; ++i) o.d->qacc[map[i]] = a_mj[i];
    mj_inverse(o.m, o.d);
    const std::string warn = checkWarnings(o.d);
    EXPECT_TRUE(warn.empty()) << warn << " in mj_inverse, state " << s;
    VecX expect(model.nv);
    for (int i = 0; i < model.nv; ++i) expect[i] = o.d->qfrc_inverse[map[i]];
    if (model.floating_base) expect.head<3>() = R.transpose() * expect.head<3>();
    for (int i = 0; i < model.nv; ++i)
      c.add(got[i], expect[i], std::max(std::abs(expect[i]), kFloor),
            entryName(model, i) + " in state " + std::to_string(s));
  }
  return c;
}

// crba(q) against MuJoCo's mass matrix: M = T^T M_mj T. Entry (i, j) relative to sqrt(M_ii M_jj),
// which is scale-free across base, leg and finger entries.
Comparison compareCrba(const Model& model, const MjOracle& o, unsigned seed) {
  Comparison c;
  Data data(model);
  const std::vector<int> map = dofMap(model, o);
  std::mt19937 rng(seed);
  std::vector<mjtNum> full(static_cast<size_t>(o.m->nv) * o.m->nv);
  for (int s = 0; s < kStates; ++s) {
    const test::State st = test::randomState(model, rng);
    const MatX& got = crba(model, data, st.q);
    const Mat3 R = setState(model, o, st.q, st.v);
    mj_forward(o.m, o.d);
    mj_fullM(o.m, full.data(), o.d->qM);
    MatX expect(model.nv, model.nv);
    for (int i = 0; i < model.nv; ++i)
      for (int j = 0; j < model.nv; ++j) expect(i, j) = full[static_cast<size_t>(map[i]) * o.m->nv + map[j]];
    if (model.floating_base) {
      MatX T = MatX::Identity(model.nv, model.nv);
      T.topLeftCorner<3, 3>() = R;
      expect = (T.transpose() * expect * T).eval();
    }
    for (int i = 0; i < model.nv; ++i)
      for (int j = 0; j < model.nv; ++j)
        c.add(got(i, j), expect(i, j), std::sqrt(expect(i, i) * expect(j, j)),
              "M(" + entryName(model, i) + ", " + entryName(model, j) + ") in state " + std::to_string(s));
  }
  return c;
}

std::string sci(double x) {
  std::ostringstream s;
  s << std::scientific << std::setprecision(2) << x;
  return s.str();
}

void report(const std::string& what, const Comparison& c) {
  std::cout << "[ oracle   ] " << what << ": max relative error " << sci(c.max_rel) << " (worst: " << c.worst
            << ")" << std::endl;
  ::testing::Test::RecordProperty("max_relative_error", sci(c.max_rel));
}

std::string joinNames(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& n : v) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// MuJoCo's message when a URDF inertia violates the triangle inequality (it refuses the model;
// balanceinertia="true" would change the inertia and so the dynamics).
bool isTriangleInequalityError(const std::string& err) { return err.find("A + B >= C") != std::string::npos; }

enum class Algo { Aba, Rnea, Crba };

// The strict checks: the merged URDF.
void checkMerged(const RobotSpec& r, bool fixed_base, Algo algo, const Vec3& offset = Vec3::Zero()) {
  const Loaded L = loadSimplan(r, fixed_base);
  if (!L.model) GTEST_SKIP() << L.skip;
  const Model& model = *L.model;
  const oracle::MergedUrdf merged = oracle::mergedUrdfForMujoco(model.urdf_path, model.floating_base);
  if (!merged.massless_bodies.empty())
    GTEST_SKIP() << r.label << ": MuJoCo refuses moving bodies with mass or inertia below mjMINVAL: "
                 << joinNames(merged.massless_bodies);
  ASSERT_EQ(merged.bodies, model.nbody()) << "bodies after merging fixed joints";
  MjOracle o;
  const std::string err = setUpOracle(model, merged.xml, o);
  ASSERT_TRUE(err.empty()) << r.label << ": " << err;
  std::string what = r.label + (fixed_base ? " (fixed base)" : "");
  if (offset.norm() > 0) what += ", root " + std::to_string(static_cast<int>(offset.norm())) + " m from the origin";
  switch (algo) {
    case Algo::Aba: {
      const Comparison c = compareAba(model, o, 1234, offset);
      report(what + ", aba vs mj_forward qacc, merged URDF", c);
      EXPECT_LT(c.max_rel, kStrictTol) << r.label << ": worst " << c.worst;
      break;
    }
    case Algo::Rnea: {
      const Comparison c = compareRnea(model, o, 2345);
      report(what + ", rnea vs mj_inverse, merged URDF", c);
      EXPECT_LT(c.max_rel, kStrictTol) << r.label << ": worst " << c.worst;
      break;
    }
    case Algo::Crba: {
      const Comparison c = compareCrba(model, o, 3456);
      report(what + ", crba vs mj_fullM, merged URDF", c);
      EXPECT_LT(c.max_rel, kStrictTol) << r.label << ": worst " << c.worst;
      break;
    }
  }
}

// The looser check: original URDF (MuJoCo fuses and diagonalizes), 1e-3.
void checkOriginal(const RobotSpec& r, bool fixed_base) {
  const Loaded L = loadSimplan(r, fixed_base);
  if (!L.model) GTEST_SKIP() << L.skip;
  const Model& model = *L.model;
  MjOracle o;
  const std::string err =
      setUpOracle(model, oracle::originalUrdfForMujoco(model.urdf_path, model.floating_base), o);
  if (err.find("mjMINVAL") != std::string::npos)
    GTEST_SKIP() << r.label << ": the original URDF has a massless moving body: " << err;
  if (isTriangleInequalityError(err))
    GTEST_SKIP() << r.label << ": a link inertia of the original URDF violates the triangle inequality and "
                 << "MuJoCo refuses it before fusing (the merged URDF, where it is fused with its fixed "
                 << "children, is checked): " << err;
  ASSERT_TRUE(err.empty()) << r.label << ": " << err;
  const Comparison c = compareAba(model, o, 4321);
  report(r.label + (fixed_base ? " (fixed base)" : "") + ", aba vs mj_forward qacc, original URDF", c);
  EXPECT_LT(c.max_rel, kOriginalTol) << r.label << ": worst " << c.worst;
}

double mujocoMass(const mjModel* m) {
  double s = 0;
  for (int b = 0; b < m->nbody; ++b) s += m->body_mass[b];
  return s;
}

// Total mass: simplan, the URDF's own sum, MuJoCo on the merged URDF (every body kept, also the root
// of a fixed base) and MuJoCo on the original URDF (which with a fixed base fuses the root and the
// links fixed to it into its world body and drops their mass).
void checkMass(const RobotSpec& r, bool fixed_base) {
  const Loaded L = loadSimplan(r, fixed_base);
  if (!L.model) GTEST_SKIP() << L.skip;
  const Model& model = *L.model;
  const double total = model.totalMass();
  const oracle::MergedUrdf merged = oracle::mergedUrdfForMujoco(model.urdf_path, model.floating_base);
  EXPECT_NEAR(total, merged.total_mass, 1e-12 * merged.total_mass) << "sum of the URDF's link masses";
  EXPECT_NEAR(model.urdf.total_mass, merged.total_mass, 1e-12 * merged.total_mass) << "Model::urdf.total_mass";
  std::ostringstream line;
  line << std::setprecision(15) << "[ oracle   ] " << r.label << (fixed_base ? " (fixed base)" : "")
       << ": total mass simplan " << total << " kg";
  if (merged.massless_bodies.empty()) {
    std::string err;
    mjModel* m = oracle::loadMujocoFromString(merged.xml, &err);
    ASSERT_TRUE(m) << err;
    EXPECT_NEAR(mujocoMass(m), total, 1e-12 * total) << "MuJoCo, merged URDF";
    line << ", MuJoCo (merged URDF) " << mujocoMass(m);
    mj_deleteModel(m);
  }
  std::string err;
  mjModel* m = oracle::loadMujocoFromString(oracle::originalUrdfForMujoco(model.urdf_path, model.floating_base), &err);
  if (m) {
    const double expect = model.floating_base ? total : total - merged.root_mass;
    EXPECT_NEAR(mujocoMass(m), expect, 1e-12 * total) << "MuJoCo, original URDF";
    line << ", MuJoCo (original URDF) " << mujocoMass(m);
    if (!model.floating_base) line << " + " << merged.root_mass << " welded to its world body";
    mj_deleteModel(m);
  } else if (err.find("mjMINVAL") != std::string::npos || isTriangleInequalityError(err)) {
    line << "; MuJoCo refuses the original URDF: " << err.substr(0, err.find('\n'));
  } else {
    ADD_FAILURE() << "MuJoCo, original URDF: " << err;
  }
  std::cout << line.str() << std::endl;
}

}  // namespace

// ---- the preprocessor's own checks -------------------------------------------------------------

// A URDF written to a temporary file, removed at the end of the scope.
struct TempUrdf {
  std::string path;
  explicit TempUrdf(const std::string& text) {
    path = (std::filesystem::temp_directory_path() /
            ("simplan_oracle_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++) + ".urdf"))
               .string();
    std::ofstream(path) << text;
  }
  ~TempUrdf() { std::remove(path.c_str()); }
  static int& counter() {
    static int n = 0;
    return n;
  }
};

TEST(UrdfForMujoco, RpyRoundTripsIncludingGimbalLock) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  double worst = 0;
  for (int i = 0; i < 2000; ++i) {
    Vec3 rpy(u(rng), u(rng) / 2, u(rng));
    if (i % 4 == 1) rpy.y() = M_PI / 2 - std::ldexp(1.0, -(i % 60));  // towards the singularity
    if (i % 4 == 2) rpy.y() = -M_PI / 2 + std::ldexp(1.0, -(i % 60));
    if (i % 4 == 3) rpy.y() = (i % 8 == 3 ? 1 : -1) * M_PI / 2;
    const Mat3 R = oracle::rpyToMatrix(rpy);
    worst = std::max(worst, (oracle::rpyToMatrix(oracle::matrixToRpy(R)) - R).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 4e-15);  // a few ulps
}

// Two links joined by a rotated fixed joint, then a moving joint: the merged mass, CoM and inertia
// (by hand: parallel-axis theorem about the combined CoM) and the composed joint frame, as MuJoCo
// reads them back.
TEST(UrdfForMujoco, MergesFixedLinksByParallelAxisTheorem) {
  const TempUrdf urdf(R"(<robot name="t">
  <mujoco><compiler discardvisual="false" meshdir="nowhere"/></mujoco>
  <link name="a"><inertial><mass value="2"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="package://missing/x.stl"/></geometry></visual></link>
  <joint name="fix" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 0 0.3" rpy="0 0 1.5707963267948966"/></joint>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="package://missing/y.stl"/></geometry></collision></link>
  <joint name="hinge" type="revolute"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><dynamics damping="5" friction="1"/></joint>
  <link name="c"><inertial><mass value="0.5"/><inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0.001" ixz="0" iyz="0"/></inertial></link>
  <gazebo reference="a"/><transmission name="x"><joint name="hinge"/></transmission>
</robot>)");
  const oracle::MergedUrdf merged = oracle::mergedUrdfForMujoco(urdf.path, true);
  EXPECT_EQ(merged.bodies, 2);
  EXPECT_EQ(merged.root, "a");
  EXPECT_DOUBLE_EQ(merged.total_mass, 3.5);
  EXPECT_DOUBLE_EQ(merged.root_mass, 3.0);
  EXPECT_TRUE(merged.massless_bodies.empty());
  std::string err;
  mjModel* m = oracle::loadMujocoFromString(merged.xml, &err);
  ASSERT_TRUE(m) << err;
  ASSERT_EQ(m->nbody, 3);  // world, a, c
  ASSERT_EQ(m->njnt, 2);
  EXPECT_EQ(m->jnt_type[0], mjJNT_FREE);
  const int a = mj_name2id(m, mjOBJ_BODY, "a"), c = mj_name2id(m, mjOBJ_BODY, "c");
  EXPECT_NEAR(m->body_mass[a], 3.0, 1e-15);
  // CoM at z = 0.1; Ixx = Iyy = 1.1 + 2 * 0.1^2 + 1 * 0.2^2 = 1.16, Izz = 1.1.
  EXPECT_NEAR(m->body_ipos[3 * a + 2], 0.1, 1e-15);
  std::vector<double> I(m->body_inertia + 3 * a, m->body_inertia + 3 * a + 3);
  std::sort(I.begin(), I.end());
  EXPECT_NEAR(I[0], 1.1, 1e-14);
  EXPECT_NEAR(I[1], 1.16, 1e-14);
  EXPECT_NEAR(I[2], 1.16, 1e-14);
  // The hinge sits at (0, 0, 0.3) + Rz(90 deg) (1, 0, 0) = (0, 1, 0.3), turned by 90 deg about z.
  EXPECT_NEAR(m->body_pos[3 * c + 0], 0.0, 1e-15);
  EXPECT_NEAR(m->body_pos[3 * c + 1], 1.0, 1e-15);
  EXPECT_NEAR(m->body_pos[3 * c + 2], 0.3, 1e-15);
  EXPECT_NEAR(std::abs(m->body_quat[4 * c + 0]), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(std::abs(m->body_quat[4 * c + 3]), std::sqrt(0.5), 1e-15);
  // No damping or friction loss is written; c's off-diagonal inertia was diagonalized by us.
  EXPECT_EQ(m->dof_damping[6], 0.0);
  EXPECT_EQ(m->dof_frictionloss[6], 0.0);
  EXPECT_EQ(m->ngeom, 0);
  mj_deleteModel(m);

  // The original-URDF variant keeps the two links apart for MuJoCo to fuse (fusestatic) itself.
  m = oracle::loadMujocoFromString(oracle::originalUrdfForMujoco(urdf.path, true), &err);
  ASSERT_TRUE(m) << err;
  EXPECT_EQ(m->nbody, 3);
  EXPECT_EQ(m->ngeom, 0);
  EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, "a")], 3.0, 1e-15);
  mj_deleteModel(m);
}

// A moving link without mass whose child has mass: simplan accepts it, MuJoCo does not; the
// preprocessor names it so the test can say why it skips.
TEST(UrdfForMujoco, ReportsMasslessMovingBodyAsMujocoDoes) {
  const TempUrdf urdf(R"(<robot name="t">
  <link name="a"><inertial><mass value="2"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <link name="b"/>
  <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><origin xyz="0 0 1"/></joint>
  <link name="c"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>)");
  const oracle::MergedUrdf merged = oracle::mergedUrdfForMujoco(urdf.path, true);
  ASSERT_EQ(merged.massless_bodies, std::vector<std::string>{"b"});
  std::string err;
  mjModel* m = oracle::loadMujocoFromString(merged.xml, &err);
  EXPECT_FALSE(m);
  EXPECT_NE(err.find("mjMINVAL"), std::string::npos) << err;
  if (m) mj_deleteModel(m);
}

// ---- simplan against MuJoCo ----------------------------------------------------------------------

TEST(MujocoOracle, AbaMatchesMujocoOnTalosReduced) { checkMerged(kTalos, false, Algo::Aba); }
TEST(MujocoOracle, AbaMatchesMujocoOnAtlasConvexHull) { checkMerged(kAtlas, false, Algo::Aba); }
TEST(MujocoOracle, AbaMatchesMujocoOnUnitreeH1) { checkMerged(kH1, false, Algo::Aba); }
TEST(MujocoOracle, AbaMatchesMujocoOnUnitreeG1) { checkMerged(kG1, false, Algo::Aba); }
TEST(MujocoOracle, AbaMatchesMujocoOnHumanoid32) { checkMerged(kHumanoid32, false, Algo::Aba); }
TEST(MujocoOracle, AbaMatchesMujocoOnBiped12) { checkMerged(kBiped12, false, Algo::Aba); }
TEST(MujocoOracle, AbaMatchesMujocoOnHumanoid33) { checkMerged(kHumanoid33, false, Algo::Aba); }
TEST(MujocoOracle, AbaMatchesMujocoOnBranchyTree) { checkMerged(kBranchy, false, Algo::Aba); }
TEST(MujocoOracle, AbaMatchesMujocoOnFixedBaseBranchyTree) { checkMerged(kBranchy, true, Algo::Aba); }
TEST(MujocoOracle, RneaMatchesMujocoInverseOnBranchyTree) { checkMerged(kBranchy, false, Algo::Rnea); }
TEST(MujocoOracle, CrbaMatchesMujocoMassMatrixOnFixedBaseBranchyTree) { checkMerged(kBranchy, true, Algo::Crba); }
TEST(MujocoOracle, AbaMatchesMujocoOnFixedBaseTalosReduced) { checkMerged(kTalos, true, Algo::Aba); }
TEST(MujocoOracle, AbaMatchesMujocoOnFixedBaseUnitreeG1) { checkMerged(kG1, true, Algo::Aba); }
// simplan works at the world origin (spatial.hpp): its rounding grows with the square of the root's
// distance from it (measured on G1: 5e-11 at 1 m, 4e-9 at 10 m, 2e-7 at 100 m, 3e-5 at 1 km).
TEST(MujocoOracle, AbaMatchesMujocoOnUnitreeG1FiftyMetresFromTheWorldOrigin) {
  checkMerged(kG1, false, Algo::Aba, Vec3(30, -40, 0));
}

TEST(MujocoOracle, AbaMatchesMujocoFusingOriginalUrdfOfTalosReduced) { checkOriginal(kTalos, false); }
TEST(MujocoOracle, AbaMatchesMujocoFusingOriginalUrdfOfAtlasConvexHull) { checkOriginal(kAtlas, false); }
TEST(MujocoOracle, AbaMatchesMujocoFusingOriginalUrdfOfUnitreeH1) { checkOriginal(kH1, false); }
TEST(MujocoOracle, AbaMatchesMujocoFusingOriginalUrdfOfUnitreeG1) { checkOriginal(kG1, false); }
TEST(MujocoOracle, AbaMatchesMujocoFusingOriginalUrdfOfHumanoid32) { checkOriginal(kHumanoid32, false); }
TEST(MujocoOracle, AbaMatchesMujocoFusingOriginalUrdfOfBiped12) { checkOriginal(kBiped12, false); }
TEST(MujocoOracle, AbaMatchesMujocoFusingOriginalUrdfOfHumanoid33) { checkOriginal(kHumanoid33, false); }
// (TALOS's original URDF is refused by MuJoCo, see checkOriginal; G1 serves as the fixed-base case.)
TEST(MujocoOracle, AbaMatchesMujocoFusingOriginalUrdfOfFixedBaseUnitreeG1) { checkOriginal(kG1, true); }

TEST(MujocoOracle, RneaMatchesMujocoInverseOnTalosReduced) { checkMerged(kTalos, false, Algo::Rnea); }
TEST(MujocoOracle, RneaMatchesMujocoInverseOnAtlasConvexHull) { checkMerged(kAtlas, false, Algo::Rnea); }
TEST(MujocoOracle, RneaMatchesMujocoInverseOnUnitreeH1) { checkMerged(kH1, false, Algo::Rnea); }
TEST(MujocoOracle, RneaMatchesMujocoInverseOnUnitreeG1) { checkMerged(kG1, false, Algo::Rnea); }
TEST(MujocoOracle, RneaMatchesMujocoInverseOnHumanoid32) { checkMerged(kHumanoid32, false, Algo::Rnea); }
TEST(MujocoOracle, RneaMatchesMujocoInverseOnBiped12) { checkMerged(kBiped12, false, Algo::Rnea); }
TEST(MujocoOracle, RneaMatchesMujocoInverseOnHumanoid33) { checkMerged(kHumanoid33, false, Algo::Rnea); }
TEST(MujocoOracle, RneaMatchesMujocoInverseOnFixedBaseTalosReduced) { checkMerged(kTalos, true, Algo::Rnea); }

TEST(MujocoOracle, CrbaMatchesMujocoMassMatrixOnTalosReduced) { checkMerged(kTalos, false, Algo::Crba); }
TEST(MujocoOracle, CrbaMatchesMujocoMassMatrixOnAtlasConvexHull) { checkMerged(kAtlas, false, Algo::Crba); }
TEST(MujocoOracle, CrbaMatchesMujocoMassMatrixOnUnitreeH1) { checkMerged(kH1, false, Algo::Crba); }
TEST(MujocoOracle, CrbaMatchesMujocoMassMatrixOnUnitreeG1) { checkMerged(kG1, false, Algo::Crba); }
TEST(MujocoOracle, CrbaMatchesMujocoMassMatrixOnHumanoid32) { checkMerged(kHumanoid32, false, Algo::Crba); }
TEST(MujocoOracle, CrbaMatchesMujocoMassMatrixOnBiped12) { checkMerged(kBiped12, false, Algo::Crba); }
TEST(MujocoOracle, CrbaMatchesMujocoMassMatrixOnHumanoid33) { checkMerged(kHumanoid33, false, Algo::Crba); }
TEST(MujocoOracle, CrbaMatchesMujocoMassMatrixOnFixedBaseTalosReduced) { checkMerged(kTalos, true, Algo::Crba); }

TEST(MujocoOracle, TotalMassMatchesMujocoOnTalosReduced) { checkMass(kTalos, false); }
TEST(MujocoOracle, TotalMassMatchesMujocoOnAtlasConvexHull) { checkMass(kAtlas, false); }
TEST(MujocoOracle, TotalMassMatchesMujocoOnUnitreeH1) { checkMass(kH1, false); }
TEST(MujocoOracle, TotalMassMatchesMujocoOnUnitreeG1) { checkMass(kG1, false); }
TEST(MujocoOracle, TotalMassMatchesMujocoOnHumanoid32) { checkMass(kHumanoid32, false); }
TEST(MujocoOracle, TotalMassMatchesMujocoOnBiped12) { checkMass(kBiped12, false); }
TEST(MujocoOracle, TotalMassMatchesMujocoOnHumanoid33) { checkMass(kHumanoid33, false); }
TEST(MujocoOracle, TotalMassMatchesMujocoOnFixedBaseTalosReduced) { checkMass(kTalos, true); }
TEST(MujocoOracle, TotalMassMatchesMujocoOnFixedBaseUnitreeG1) { checkMass(kG1, true); }

}  // namespace simplan
