// The simulator against closed forms: resting depth, sticking and sliding on an incline, rolling,
// energy loss on impact, momentum in flight; and the bundled humanoid standing still.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/simulator.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

constexpr double kG = 9.81;

// A one-link floating robot with the given collision element and contact parameters.
Model oneBody(const std::string& name, const std::string& geometry, double mass, const std::string& inertia,
              const std::string& contact, double spacing, const std::string& law = "") {
  const fs::path dir = fs::temp_directory_path() / ("simplan_sim_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / (name + ".urdf")) << "<robot name=\"" << name << "\"><link name=\"body\"><inertial><mass value=\""
                                        << mass << "\"/>" << inertia << "</inertial><collision><geometry>" << geometry
                                        << "</geometry></collision></link></robot>\n";
  std::ofstream(dir / (name + ".yaml")) << "urdf: " << name << ".urdf\ngeometry: {spacing: " << spacing
                                        << "}\ncontact:\n  default: " << contact << "\n"
                                        << (law.empty() ? "" : "  law: " + law + "\n");
  return loadRobot((dir / (name + ".yaml")).string());
}

Model box(double mass, const Vec3& size, const std::string& contact, double spacing, const std::string& law = "") {
  const double ix = mass / 12 * (size.y() * size.y() + size.z() * size.z());
  const double iy = mass / 12 * (size.x() * size.x() + size.z() * size.z());
  const double iz = mass / 12 * (size.x() * size.x() + size.y() * size.y());
  std::ostringstream g, in;
  g << "<box size=\"" << size.x() << " " << size.y() << " " << size.z() << "\"/>";
  in << "<inertia ixx=\"" << ix << "\" iyy=\"" << iy << "\" izz=\"" << iz << "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>";
  return oneBody("box", g.str(), mass, in.str(), contact, spacing, law);
}

VecX placed(const Model& m, const Vec3& p, const Mat3& R = Mat3::Identity()) {
  VecX q = m.neutral();
  q.head<3>() = p;
  q.segment<4>(3) = Eigen::Quaterniond(R).coeffs();
  return q;
}

Environment incline(double slope) {
  Environment env;
  env.planes.push_back({Eigen::AngleAxisd(slope, Vec3::UnitY()) * Vec3::UnitZ(), 0.0});
  return env;
}

TEST(Simulator, BoxSettlesAtWeightOverStiffness) {
  // 0.2 x 0.2 x 0.1 m at spacing 0.1: a 3 x 3 grid on the bottom face.
  const Model m = box(10.0, Vec3(0.2, 0.2, 0.1), "{kp: 1.0e4, kd: 300, kp_h: 1.0e4, kd_h: 300, mu: 0.8}", 0.1);
  const Simulator sim(m, Environment::flatGround());
  SimData d(sim);
  reset(sim, d, placed(m, Vec3(0, 0, 0.05)), VecX::Zero(m.nv));
  for (int k = 0; k < 3000; ++k) step(sim, d, VecX());
  const double depth = -(d.q[2] - 0.05);
  EXPECT_NEAR(depth, 10.0 * kG / (9 * 1.0e4), 1e-9);
  EXPECT_EQ(d.sensors.touching, 9);
  EXPECT_EQ(d.sensors.sticking, 9);
}

// The patch law: a body's contact stiffness is its own, not its vertices'. Resting flat, every
// bottom vertex is pressed in equally, so the box sinks m g / kp whether its bottom face has 9
// vertices or 441, with the exact law and with the smoothed one; the vertex law sinks m g / (n kp).
// (The vertex law is checked exactly only: on 441 vertices it sinks a fifth of the smoothing length.)
TEST(Simulator, APatchSinksTheSameHoweverFinelyItIsSampled) {
  const double mass = 10, kp = 1.0e5;
  const std::string params = "{kp: 1.0e5, kd: 2000, kp_h: 1.0e5, kd_h: 2000, mu: 0.8}";
  for (const double spacing : {0.1, 0.02, 0.01}) {
    const int n = static_cast<int>(std::lround(0.2 / spacing)) + 1;  // per side of the bottom face
    for (const double eps : {0.0, 1e-5}) {
      SCOPED_TRACE(testing::Message() << "spacing " << spacing << ", smoothing " << eps);
      for (const char* law : {"patch", "vertex"}) {
        if (eps > 0 && std::string(law) == "vertex") continue;
        const Model m = box(mass, Vec3(0.2, 0.2, 0.1), params, spacing, law);
        SimOptions o;
        o.contact_smoothing = eps;
        if (eps > 0) o.anchor = AnchorMode::Drag;
        const Simulator sim(m, Environment::flatGround(), o);
        SimData d(sim);
        reset(sim, d, placed(m, Vec3(0, 0, 0.05)), VecX::Zero(m.nv));
        for (int k = 0; k < 3000; ++k) step(sim, d, VecX());
        const double depth = -(d.q[2] - 0.05);
        const double expected = std::string(law) == "patch" ? mass * kG / kp : mass * kG / (n * n * kp);
        EXPECT_NEAR(depth, expected, eps > 0 ? 2 * eps : 1e-9) << law;
        EXPECT_EQ(d.sensors.touching, n * n) << law;
      }
    }
  }
}

// Dropped from 2 cm, the patch's impact does not depend on the sampling either: the deepest sink and
// the peak force of 9 and 441 vertices agree, where the vertex law's differ by their count.
TEST(Simulator, APatchDroppedOnTheGroundHitsTheSameHoweverFinelyItIsSampled) {
  std::vector<double> deepest, peak;
  for (const double spacing : {0.1, 0.01}) {
    const Model m = box(10, Vec3(0.2, 0.2, 0.1), "{kp: 1.0e5, kd: 2000, kp_h: 1.0e5, kd_h: 2000, mu: 0.8}", spacing, "patch");
    const Simulator sim(m, Environment::flatGround());
    SimData d(sim);
    reset(sim, d, placed(m, Vec3(0, 0, 0.07)), VecX::Zero(m.nv));
    double low = 1, top = 0;
    for (int k = 0; k < 1000; ++k) {
      step(sim, d, VecX());
      ASSERT_TRUE(d.q.allFinite());
      low = std::min(low, d.q[2]), top = std::max(top, d.sensors.contact_force);
    }
    deepest.push_back(0.05 - low), peak.push_back(top);
  }
  EXPECT_GT(deepest[0], 0);
  EXPECT_NEAR(deepest[1], deepest[0], 0.02 * deepest[0]);
  EXPECT_NEAR(peak[1], peak[0], 0.02 * peak[0]);
}

// A dense mesh link, dropped and pressed onto the ground: G1's wrist link (1,767 hull vertices) and
// the same link cut to 16 vertices (geometry.max_vertices). Under the patch law the two sink alike,
// light or pressed by ten times the weight, and stay finite; under the vertex law, with the same
// values per vertex, the dense link is a hundred times stiffer and sinks a hundred times less, or
// its explicit springs blow up at 1 ms.
TEST(Simulator, ADenseMeshLinkSinksUnderThePatchLawAsItsReducedHullDoes) {
  const std::string shared = test::sharedRobotsDir();
  if (shared.empty()) GTEST_SKIP() << "../shared/robots is absent";
  const std::string mesh = shared + "/unitree_g1/robots/g1_description/meshes/left_wrist_yaw_link.STL";
  if (!fs::exists(mesh)) GTEST_SKIP() << mesh << " is absent";
  const std::string contact = "{kp: 1.0e5, kd: 2000, kp_h: 1.0e5, kd_h: 2000, mu: 0.8}";
  auto sink = [&](const std::string& law, double mass, int max_vertices, bool& finite) {
    const std::string in = "<inertia ixx=\"1e-3\" iyy=\"1e-3\" izz=\"1e-3\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>";
    Model m = oneBody("wrist_" + law + std::to_string(max_vertices), "<mesh filename=\"" + mesh + "\"/>", mass, in,
                      contact, 0.04, law);
    if (max_vertices) {
      LoadOptions o;
      o.max_vertices = max_vertices;
      m = loadRobot(fs::path(m.overlay_path).string(), o);
    }
    const Simulator sim(m, Environment::flatGround());
    SimData d(sim);
    VecX q = placed(m, Vec3::Zero());
    q[2] = groundedRootHeight(m, q) + 0.02;
    reset(sim, d, q, VecX::Zero(m.nv));
    finite = true;
    double low = 0;
    for (int k = 0; k < 2000 && finite; ++k) {
      step(sim, d, VecX());
      finite = d.q.allFinite() && d.v.allFinite();
      // The deepest point of the link below the ground at rest, from the vertices.
      if (finite && k == 1999) {
        Data fk(m);
        forwardKinematics(m, fk, d.q);
        for (int v = 0; v < m.nvertex(); ++v) low = std::min(low, (fk.oMb[0] * m.vertices[v]).z());
      }
    }
    return -low;
  };
  for (const double mass : {1.0, 10.0}) {
    SCOPED_TRACE(testing::Message() << "mass " << mass << " kg");
    bool ok_full = false, ok_cut = false;
    const double full = sink("patch", mass, 0, ok_full), cut = sink("patch", mass, 16, ok_cut);
    ASSERT_TRUE(ok_full && ok_cut);
    EXPECT_GT(full, 0.5 * mass * kG / 1.0e5) << "it rests on the ground";
    EXPECT_NEAR(full, cut, 0.3 * cut);
    bool ok_vertex = false;
    const double vertex = sink("vertex", mass, 0, ok_vertex);
    if (ok_vertex) {
      // Stiffer by its vertex count. It diverged before the friction cone check after the solve; now
      // it lands and rests on a few vertices of an edge, sinking 0.025 and 0.21 mm against the patch
      // law's 0.13 and 1.3 mm.
      EXPECT_LT(vertex, 0.3 * full);
    }
    std::printf("[ INFO     ] %.0f kg: patch law sinks %.3g mm (full hull) and %.3g mm (16 vertices); vertex law %s\n",
                mass, 1e3 * full, 1e3 * cut, ok_vertex ? (std::to_string(1e3 * vertex) + " mm").c_str() : "diverged");
  }
}

TEST(Simulator, AnUnknownContactLawIsAnErrorNamingTheKey) {
  try {
    box(1, Vec3(0.2, 0.2, 0.1), "{kp: 1.0e4}", 0.1, "springy");
    FAIL() << "an unknown law must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("box.yaml:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'contact.law': unknown law 'springy'"), std::string::npos) << e.what();
  }
}

TEST(Simulator, BlockSticksBelowFrictionAngleAndSlidesAbove) {
  const double mu = 0.5;
  const Model m = box(5.0, Vec3(0.2, 0.2, 0.1), "{kp: 2.0e4, kd: 500, kp_h: 2.0e4, kd_h: 500, mu: 0.5}", 0.1);
  for (const double slope : {0.8 * std::atan(mu), 1.4 * std::atan(mu)}) {
    SCOPED_TRACE(slope);
    const Environment env = incline(slope);
    const Simulator sim(m, env);
    SimData d(sim);
    const Mat3 R = Eigen::AngleAxisd(slope, Vec3::UnitY()).toRotationMatrix();
    reset(sim, d, placed(m, R * Vec3(0, 0, 0.05), R), VecX::Zero(m.nv));
    const Vec3 down = R * Vec3::UnitX();  // along the slope, downhill for a positive rotation about y
    auto along = [&] { return d.q.head<3>().dot(down); };
    for (int k = 0; k < 500; ++k) step(sim, d, VecX());
    const double s0 = along();
    const double t0 = d.time;
    for (int k = 0; k < 1000; ++k) step(sim, d, VecX());
    const double s1 = along();
    for (int k = 0; k < 1000; ++k) step(sim, d, VecX());
    const double s2 = along();
    if (std::tan(slope) < mu) {
      EXPECT_LT(std::abs(s2 - s0), 1e-5);
    } else {
      // Constant acceleration a: s(t0 + 2T) - 2 s(t0 + T) + s(t0) = a T^2.
      const double T = 1.0;
      const double a = (s2 - 2 * s1 + s0) / (T * T);
      EXPECT_NEAR(a, kG * (std::sin(slope) - mu * std::cos(slope)), 0.01 * kG * std::sin(slope));
      EXPECT_GT(d.sensors.sliding, 0);
      (void)t0;
    }
  }
}

// A box landing with a sideways speed: in every step the friction applied (read from its momentum)
// stays within mu times the normal force applied, and the box slides on as Coulomb friction lets it.
// Each vertex's cap takes its explicit normal force, which the implicit normal damper can cancel
// within the step; without the cone check after the solve the step after the impact applied 19
// times mu f_n of friction.
TEST(Simulator, ALandingBoxsFrictionStaysInsideTheCone) {
  const double mu = 0.8;
  const Model m = box(2.0, Vec3(0.2, 0.1, 0.05), "{kp: 8.18e4, kd: 2.34e3, kp_h: 8.18e4, kd_h: 2.34e3, mu: 0.8}", 0.02);
  for (const auto& [vx, vz] : std::vector<std::pair<double, double>>{{1.0, -0.3}, {0.3, -1.0}, {1.0, -0.1}}) {
    SCOPED_TRACE("landing at " + std::to_string(vz) + " m/s with " + std::to_string(vx) + " m/s sideways");
    const Simulator sim(m, Environment::flatGround());
    SimData d(sim);
    VecX v = VecX::Zero(m.nv);
    v[0] = vx, v[2] = vz;  // the root frame is the world's: the box is upright
    reset(sim, d, placed(m, Vec3(0, 0, 0.0255)), v);
    Data data(m);
    const double dt = sim.options().dt, mass = m.totalMass();
    double worst = 0, touchdown = -1, speed_then = 0;
    for (int k = 0; k < 200; ++k) {
      const Vec3 p = momentum(m, data, d.q, d.v).tail<3>();
      step(sim, d, VecX());
      const Vec3 f = (momentum(m, data, d.q, d.v).tail<3>() - p) / dt - mass * m.gravity;
      if (f.z() > 1) {
        worst = std::max(worst, f.head<2>().norm() / f.z());
        if (touchdown < 0) touchdown = d.time, speed_then = d.v[0];
      }
    }
    ASSERT_GT(touchdown, 0) << "the box landed";
    EXPECT_LE(worst, mu * 1.05) << "friction over the normal force applied, worst step";
    // Coulomb friction takes off at most mu g per second of sideways speed once it has landed.
    if (d.v[0] > 1e-3) {
      EXPECT_LE(speed_then - d.v[0], mu * kG * (d.time - touchdown) * 1.05);
    }
  }
}

TEST(Simulator, SphereRollsDownAnInclineWithoutSlipping) {
  // A solid sphere rolling without slipping accelerates at 5/7 g sin(slope), sliding at g sin(slope).
  const double r = 0.1, mass = 2.0, slope = 0.2;
  std::ostringstream in;
  in << "<inertia ixx=\"" << 0.4 * mass * r * r << "\" iyy=\"" << 0.4 * mass * r * r << "\" izz=\""
     << 0.4 * mass * r * r << "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>";
  const Model m = oneBody("ball", "<sphere radius=\"0.1\"/>", mass, in.str(),
                          "{kp: 5.0e4, kd: 50, kp_h: 5.0e4, kd_h: 50, mu: 1.0}", 0.006);
  const Simulator sim(m, incline(slope));
  SimData d(sim);
  const Mat3 R = Eigen::AngleAxisd(slope, Vec3::UnitY()).toRotationMatrix();
  reset(sim, d, placed(m, R * Vec3(0, 0, r)), VecX::Zero(m.nv));
  const Vec3 down = R * Vec3::UnitX();
  std::vector<double> s;
  // No slip: the contact point is at rest, v = w x r (root-frame velocities of a root at the centre).
  // Its speed over the sphere's, averaged over the last second: the sampled sphere rolls from vertex to
  // vertex, and the ratio at one instant wanders between 1 and 2%; sliding without rolling would be 1.
  double slip = 0;
  int samples = 0;
  for (int k = 0; k <= 1500; ++k) {
    if (k % 500 == 0) s.push_back(d.q.head<3>().dot(down));
    step(sim, d, VecX());
    if (k >= 500) {
      const Mat3 Rb = Eigen::Quaterniond(d.q[6], d.q[3], d.q[4], d.q[5]).toRotationMatrix();
      const Vec3 v = Rb * d.v.head<3>(), w = Rb * d.v.segment<3>(3);
      slip += (v + w.cross(-r * (R * Vec3::UnitZ()))).norm() / v.norm();
      ++samples;
    }
  }
  const double a = (s[3] - 2 * s[2] + s[1]) / (0.5 * 0.5);
  EXPECT_NEAR(a, 5.0 / 7.0 * kG * std::sin(slope), 0.03 * kG * std::sin(slope));
  EXPECT_LT(slip / samples, 0.02);
}

TEST(Simulator, DampedDropLosesEnergy) {
  const Model m = box(5.0, Vec3(0.2, 0.2, 0.1), "{kp: 2.0e4, kd: 100, kp_h: 2.0e4, kd_h: 100, mu: 0.8}", 0.1);
  const Simulator sim(m, Environment::flatGround());
  SimData d(sim);
  const double h0 = 0.3;
  reset(sim, d, placed(m, Vec3(0, 0, 0.05 + h0)), VecX::Zero(m.nv));
  auto energy = [&] {
    Data data(m);
    return kineticEnergy(m, data, d.q, d.v) + potentialEnergy(m, data, d.q);
  };
  const double e0 = energy();
  bool touched = false;
  double apex_after = -1;
  for (int k = 0; k < 3000; ++k) {
    step(sim, d, VecX());
    touched = touched || d.sensors.touching > 0;
    if (touched && d.sensors.touching == 0) apex_after = std::max(apex_after, d.q[2] - 0.05);
  }
  EXPECT_TRUE(touched);
  EXPECT_LT(apex_after, 0.5 * h0);  // any rebound is lower than the drop
  EXPECT_LT(energy(), e0 - 0.9 * 5.0 * kG * h0);
}

TEST(Simulator, MomentumIsConservedInFlight) {
  const Model m = loadRobot("humanoid32");
  SimOptions opt;
  opt.dt = 1e-4;  // the momentum map depends on q, so semi-implicit Euler keeps it to O(dt)
  const Simulator sim(m, Environment::flatGround(), opt);
  SimData d(sim);
  std::mt19937 rng(3);
  auto s = test::randomState(m, rng);
  s.q.head<3>() = Vec3(0, 0, 20.0);
  reset(sim, d, s.q, 0.2 * s.v);
  Data data(m);
  const Vec6 h0 = momentum(m, data, d.q, d.v);
  const Vec3 c0 = centerOfMass(m, data, d.q);
  VecX target = m.postures.at("kneel");
  const int n = 2000;
  for (int k = 0; k < n; ++k) step(sim, d, target);  // the servos work hard, internally
  EXPECT_EQ(d.sensors.touching, 0);
  const Vec6 h1 = momentum(m, data, d.q, d.v);
  const Vec3 c1 = centerOfMass(m, data, d.q);
  const double M = m.totalMass(), t = n * opt.dt;
  const Vec3 dp = h1.tail<3>() - h0.tail<3>() - M * m.gravity * t;
  EXPECT_LT(dp.norm(), 1e-3 * M * kG * t);
  // Angular momentum about the centre of mass: L_O - c x p.
  const Vec3 L0 = h0.head<3>() - c0.cross(h0.tail<3>()), L1 = h1.head<3>() - c1.cross(h1.tail<3>());
  EXPECT_LT((L1 - L0).norm(), 1e-2 * std::max(1.0, L0.norm()));
}

// The root pose sensors report the state the step started from: a known rotation, given by either
// of its two quaternions, comes out as angle times axis.
TEST(Simulator, RootSensorsGiveThePositionAndRotationVector) {
  const Model m = loadRobot("humanoid32");
  const Simulator sim(m, Environment::flatGround());
  SimData d(sim);
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  for (const double angle : {0.0, 1e-9, 0.7, 3.0}) {
    for (const double sign : {1.0, -1.0}) {
      VecX q = m.neutral();
      const Eigen::Quaterniond quat(Eigen::AngleAxisd(angle, axis));
      q.head<3>() = Vec3(0.1, -0.2, 5.0);
      q.segment<4>(3) = sign * quat.coeffs();  // (x, y, z, w): -quat is the same rotation
      reset(sim, d, q, VecX::Zero(m.nv));
      step(sim, d, q.tail(m.nj()));
      EXPECT_LT((d.sensors.root_position - Vec3(0.1, -0.2, 5.0)).norm(), 1e-15);
      EXPECT_LT((d.sensors.root_rotation - angle * axis).norm(), 1e-12) << angle << " " << sign;
    }
  }
}

class Humanoid : public ::testing::Test {
 protected:
  Humanoid() : m_(loadRobot("humanoid32")) {}
  VecX standing() const { return configurationOnGround(m_, m_.postures.at("stand")); }
  Model m_;
};

TEST_F(Humanoid, AnchorsHoldAStandingRobotStill) {
  const Simulator sim(m_, Environment::flatGround());
  SimData d(sim);
  reset(sim, d, standing(), VecX::Zero(m_.nv));
  const VecX target = m_.postures.at("stand");
  for (int k = 0; k < 2000; ++k) step(sim, d, target);
  const Vec3 p2 = d.q.head<3>();
  for (int k = 0; k < 8000; ++k) step(sim, d, target);
  EXPECT_LT((d.q.head<3>() - p2).norm(), 1e-3);
  EXPECT_EQ(d.sensors.sliding, 0);
  // At rest the feet carry the weight, the IMU reads gravity and no rotation.
  const double fz = d.sensors.foot_wrench[0][2] + d.sensors.foot_wrench[1][2];
  EXPECT_NEAR(fz, m_.totalMass() * kG, 0.01 * m_.totalMass() * kG);
  EXPECT_NEAR(d.sensors.imu_accel.norm(), kG, 0.01);
  EXPECT_LT(d.sensors.imu_gyro.norm(), 1e-3);
  EXPECT_EQ(d.sensors.env_collisions, 0);
}

TEST_F(Humanoid, LyingOnTheGroundCountsEnvironmentCollisions) {
  const Simulator sim(m_, Environment::flatGround());
  SimData d(sim);
  VecX q = standing();
  q.segment<4>(3) = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY())).coeffs();
  q[2] = groundedRootHeight(m_, q);
  reset(sim, d, q, VecX::Zero(m_.nv));
  int most = 0;
  for (int k = 0; k < 200; ++k) {
    step(sim, d, m_.postures.at("stand"));
    most = std::max(most, d.sensors.env_collisions);
  }
  EXPECT_GT(most, 0);
}

TEST_F(Humanoid, HandInTheChestCountsASelfCollision) {
  LoadOptions fixed;
  fixed.fixed_base = true;
  const Model m = loadRobot("humanoid32", fixed);
  SimOptions opt;
  opt.self_collision_every = 1;
  const Simulator sim(m, Environment{}, opt);
  SimData d(sim);
  VecX target = m.postures.at("stand");
  reset(sim, d, target, VecX::Zero(m.nv));
  step(sim, d, target);
  EXPECT_EQ(d.sensors.self_collisions, 0);
  // The left hand driven into the chest.
  target[m.jointIndex("l_shoulder_p")] = -0.75;
  target[m.jointIndex("l_shoulder_r")] = 0.4;
  target[m.jointIndex("l_shoulder_y")] = -1.8;
  target[m.jointIndex("l_elbow_p")] = -2.0;
  int most = 0;
  for (int k = 0; k < 1500; ++k) {
    step(sim, d, target);
    most = std::max(most, d.sensors.self_collisions);
  }
  EXPECT_GT(most, 0);
}

TEST_F(Humanoid, TorqueIsClampedAtTheEffortLimit) {
  const Simulator sim(m_, Environment::flatGround());
  SimData d(sim);
  reset(sim, d, standing(), VecX::Zero(m_.nv));
  VecX target = m_.postures.at("stand");
  const int knee = m_.jointIndex("l_knee_p");
  target[knee] += 1.5;  // far from where the knee is: kp * 1.5 exceeds the effort limit
  step(sim, d, target);
  EXPECT_GE(d.sensors.clamped, 1);
  EXPECT_DOUBLE_EQ(d.sensors.tau[m_.joints[knee].v_index], m_.joints[knee].effort_limit);
}

// A knee driven 1 rad past either end of its range stops there: at rest its stop carries the clamped
// servo and gravity, (effort - g(q)) / limit_kp past the limit (g from RNEA at zero speed). Without
// the stop the same drive bends it far past the limit.
TEST_F(Humanoid, AJointDrivenPastItsRangeRestsAtItsStop) {
  LoadOptions fixed;
  fixed.fixed_base = true;
  const Model with_stop = loadRobot("humanoid32", fixed);
  Model without = with_stop;
  const int knee = with_stop.jointIndex("l_knee_p");
  const Joint& jt = with_stop.joints[knee];
  without.joints[knee].limit_kp = without.joints[knee].limit_kd = 0;
  ASSERT_GT(jt.limit_kp, jt.kp) << "the loader's default stop";
  for (const double side : {1.0, -1.0}) {
    const double limit = side > 0 ? jt.upper : jt.lower;
    SCOPED_TRACE(side > 0 ? "upper" : "lower");
    const auto drive = [&](const Model& m) {
      const Simulator sim(m, Environment{});
      SimData d(sim);
      VecX target = m.postures.at("stand");
      target[knee] = limit - 0.3 * side;  // start inside, then drive 1 rad past the limit
      reset(sim, d, target, VecX::Zero(m.nv));
      target[knee] = limit + side;
      for (int k = 0; k < 2000; ++k) step(sim, d, target);
      EXPECT_LT(d.v.norm(), 1e-3) << "at rest";
      return d.q;
    };
    const VecX q = drive(with_stop);
    Data data(with_stop);
    const double g = rnea(with_stop, data, q, VecX::Zero(with_stop.nv), VecX::Zero(with_stop.nv))[jt.v_index];
    const double expected = (side * jt.effort_limit - g) / jt.limit_kp;
    EXPECT_NEAR(q[jt.q_index] - limit, expected, 0.02 * std::abs(expected) + 1e-6);
    EXPECT_LT(std::abs(q[jt.q_index] - limit), 0.01);
    EXPECT_GT(side * (drive(without)[jt.q_index] - limit), 0.3) << "without the stop the knee passes its limit";
  }
}

// Dropped 3 cm onto its soles, the robot's momentum changes by what its foot sensors read plus
// gravity, through the landing: the sensors report the force each step applied, implicit dampers
// included, and not the explicit kd v_n of the vertices that first touch.
TEST_F(Humanoid, FootSensorsReadTheImpulseOfALanding) {
  const Simulator sim(m_, Environment::flatGround());
  SimData d(sim);
  VecX q = standing();
  q[2] += 0.03;
  reset(sim, d, q, VecX::Zero(m_.nv));
  Data data(m_);
  const Vec3 p0 = momentum(m_, data, d.q, d.v).tail<3>();
  const double dt = sim.options().dt;
  Vec3 impulse = Vec3::Zero();
  double peak = 0;
  const VecX target = m_.postures.at("stand");
  for (int k = 0; k < 400; ++k) {
    const VecX before = d.q;
    step(sim, d, target);
    forwardKinematics(m_, data, before);  // the sensors are of the state the step started from
    for (int side = 0; side < 2; ++side) {
      const Pose foot = framePose(m_, data, side == 0 ? m_.left_foot : m_.right_foot);
      impulse += dt * (foot.R * d.sensors.foot_wrench[side].head<3>());
      peak = std::max(peak, d.sensors.foot_wrench[side].head<3>().norm());
    }
  }
  const double T = 400 * dt;
  const Vec3 change = momentum(m_, data, d.q, d.v).tail<3>() - p0 - T * m_.totalMass() * m_.gravity;
  std::cout << "[          ] landing: sensor impulse " << impulse.z() << " N s, momentum change less gravity's "
            << change.z() << " N s, peak foot force " << peak << " N\n";
  ASSERT_GT(impulse.z(), 0.5 * T * m_.totalMass() * kG) << "the feet carried the robot";
  EXPECT_NEAR(impulse.z(), change.z(), 0.01 * change.z());
}

TEST_F(Humanoid, SameInputsGiveTheSameTrajectoryBitForBit) {
  const Simulator sim(m_, Environment::flatGround());
  SimData a(sim), b(sim);
  const VecX q0 = standing();
  reset(sim, a, q0, VecX::Zero(m_.nv));
  reset(sim, b, q0, VecX::Zero(m_.nv));
  const VecX target = m_.postures.at("kneel");
  for (int k = 0; k < 1500; ++k) step(sim, a, target);
  for (int k = 0; k < 1500; ++k) step(sim, b, target);
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.v, b.v);
}


// The smoothed contact law (SimOptions::contact_smoothing) at rest: each of the 9 vertices carries
// m g / 9 = sigmoid(z) s softplus(softplus(z)) with z = d / eps and s = kp eps, solved for d.
TEST(SmoothContact, BoxSettlesWhereTheSmoothedForceCarriesItsWeight) {
  const double kp = 1.0e4, eps = 2e-3;
  const Model m = box(10.0, Vec3(0.2, 0.2, 0.1), "{kp: 1.0e4, kd: 300, kp_h: 1.0e4, kd_h: 300, mu: 0.8}", 0.1);
  SimOptions o;
  o.contact_smoothing = eps;
  o.anchor = AnchorMode::Drag;
  const Simulator sim(m, Environment::flatGround(), o);
  SimData d(sim);
  reset(sim, d, placed(m, Vec3(0, 0, 0.05)), VecX::Zero(m.nv));
  for (int k = 0; k < 4000; ++k) step(sim, d, VecX());
  const double fn = 10.0 * kG / 9, fscale = kp * eps;
  auto force = [&](double z) { return fscale / (1 + std::exp(-z)) * std::log1p(std::exp(std::log1p(std::exp(z)))); };
  double lo = -8, hi = 8;  // force is increasing in z
  for (int i = 0; i < 200; ++i) (force(0.5 * (lo + hi)) < fn ? lo : hi) = 0.5 * (lo + hi);
  const double expect = eps * 0.5 * (lo + hi);
  EXPECT_NEAR(-(d.q[2] - 0.05), expect, 1e-9);
  EXPECT_GT(std::abs(expect - 10.0 * kG / (9 * kp)), 1e-5);  // the smoothing shows at this eps
  EXPECT_EQ(d.sensors.touching, expect > 0 ? 9 : 0);
}

// Sliding down an incline above the friction angle: as eps -> 0 the smoothed rollout approaches the
// exact one (with dragged anchors), the error shrinking with eps.
TEST(SmoothContact, ApproachesTheExactLawAsTheSmoothingVanishes) {
  const double mu = 0.5, slope = 1.3 * std::atan(mu);
  const Model m = box(5.0, Vec3(0.2, 0.2, 0.1), "{kp: 2.0e4, kd: 500, kp_h: 2.0e4, kd_h: 500, mu: 0.5}", 0.1);
  const Environment env = incline(slope);
  const Mat3 R = Eigen::AngleAxisd(slope, Vec3::UnitY()).toRotationMatrix();
  auto run = [&](double eps) {
    SimOptions o;
    o.anchor = AnchorMode::Drag;
    o.contact_smoothing = eps;
    const Simulator sim(m, env, o);
    SimData d(sim);
    reset(sim, d, placed(m, R * Vec3(0, 0, 0.0495), R), VecX::Zero(m.nv));
    for (int k = 0; k < 1500; ++k) step(sim, d, VecX());
    return VecX(d.q.head<3>());
  };
  const VecX exact = run(0);
  double prev = 1e9;
  for (double eps : {1e-3, 1e-4, 1e-5, 1e-6}) {
    const double err = (run(eps) - exact).norm();
    EXPECT_LT(err, prev) << "eps " << eps;
    prev = err;
  }
  const double coarse = (run(1e-3) - exact).norm();
  EXPECT_LT(prev, 1e-3);
  EXPECT_GT(coarse, 10 * prev);  // eps = 1 mm is visibly different, 1 um much closer
}

TEST(SmoothContact, NegativeSmoothingIsRejected) {
  SimOptions o;
  o.contact_smoothing = -1;
  EXPECT_FALSE(o.validate().empty());
}

}  // namespace
}  // namespace simplan
