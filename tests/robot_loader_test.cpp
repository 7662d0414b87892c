// The loader against an independent reading of the same URDF files: a few lines of tinyxml2 here
// count links and joints and sum masses and centres of mass with their own kinematics, so a merging
// or frame error in the loader shows up as a mismatch.
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"
#include "simplan/robot_loader.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;

namespace simplan {
namespace {

// --- an independent URDF reader -----------------------------------------------------------------

Vec3 parseVec(const char* s, Vec3 def = Vec3::Zero()) {
  if (!s) return def;
  std::istringstream in(s);
  Vec3 v;
  in >> v.x() >> v.y() >> v.z();
  return v;
}

Pose parseOrigin(const tinyxml2::XMLElement* parent) {
  const auto* o = parent ? parent->FirstChildElement("origin") : nullptr;
  if (!o) return Pose();
  const Vec3 xyz = parseVec(o->Attribute("xyz"));
  const Vec3 rpy = parseVec(o->Attribute("rpy"));
  const Mat3 R = (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                  Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
                     .toRotationMatrix();
  return Pose(R, xyz);
}

struct IndependentCount {
  int links = 0;
  int dof = 0;
  std::map<std::string, int> by_type;
  double mass = 0;
  Vec3 com = Vec3::Zero();  // all joints at 0 (clamped into limits), root at the origin
};

IndependentCount countUrdf(const std::string& path) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile(path.c_str()), tinyxml2::XML_SUCCESS);
  const auto* robot = doc.FirstChildElement("robot");
  IndependentCount c;
  std::map<std::string, const tinyxml2::XMLElement*> links;
  std::map<std::string, std::pair<std::string, Pose>> parent_of;  // child -> (parent, joint pose at q0)
  for (const auto* e = robot->FirstChildElement("link"); e; e = e->NextSiblingElement("link")) {
    links[e->Attribute("name")] = e;
    ++c.links;
  }
  for (const auto* e = robot->FirstChildElement("joint"); e; e = e->NextSiblingElement("joint")) {
    const std::string type = e->Attribute("type");
    ++c.by_type[type];
    if (type == "revolute" || type == "continuous" || type == "prismatic") ++c.dof;
    Pose p = parseOrigin(e);
    // At q = 0 clamped into the limits a revolute joint may sit away from 0.
    double q0 = 0;
    if (const auto* lim = e->FirstChildElement("limit"); lim && type != "continuous" && type != "fixed") {
      const double lo = lim->DoubleAttribute("lower", 0), hi = lim->DoubleAttribute("upper", 0);
      q0 = std::clamp(0.0, lo, hi);
    }
    if (q0 != 0) {
      const auto* ax = e->FirstChildElement("axis");
      const Vec3 a = parseVec(ax ? ax->Attribute("xyz") : nullptr, Vec3::UnitX()).normalized();
      if (type == "prismatic")
        p = p * Pose(Mat3::Identity(), a * q0);
      else
        p = p * Pose(Eigen::AngleAxisd(q0, a).toRotationMatrix(), Vec3::Zero());
    }
    parent_of[e->FirstChildElement("child")->Attribute("link")] = {
        e->FirstChildElement("parent")->Attribute("link"), p};
  }
  std::map<std::string, Pose> world;
  std::function<Pose(const std::string&)> poseOf = [&](const std::string& l) -> Pose {
    if (auto it = world.find(l); it != world.end()) return it->second;
    auto it = parent_of.find(l);
    const Pose p = it == parent_of.end() ? Pose() : poseOf(it->second.first) * it->second.second;
    return world[l] = p;
  };
  Vec3 moment = Vec3::Zero();
  for (const auto& [name, e] : links) {
    const auto* in = e->FirstChildElement("inertial");
    if (!in) continue;
    const double m = in->FirstChildElement("mass")->DoubleAttribute("value");
    c.mass += m;
    moment += m * (poseOf(name) * parseOrigin(in).p);
  }
  c.com = moment / c.mass;
  return c;
}

// --- helpers ------------------------------------------------------------------------------------

struct SharedRobot {
  std::string urdf;
  std::map<std::string, std::string> packages;
};

// Package mappings as given in ../shared/robots/README.md.
std::vector<SharedRobot> sharedRobots() {
  return {
      {"talos/urdf/talos_reduced.urdf", {{"talos_data", "talos"}}},
      {"talos/urdf/talos_full_v2.urdf", {{"talos_data", "talos"}}},
      {"atlas/atlas/atlas_convex_hull.urdf", {{"drake_models", "atlas"}}},
      {"atlas/atlas/atlas_minimal_contact.urdf", {{"drake_models", "atlas"}}},
      {"unitree_h1/robots/h1_description/urdf/h1.urdf", {{"h1_description", "unitree_h1/robots/h1_description"}}},
      {"unitree_g1/robots/g1_description/g1_29dof_rev_1_0.urdf", {}},
      {"berkeley_humanoid_lite_biped/data/urdf/berkeley_humanoid_lite_biped.urdf", {}},
      {"icub/iCub/robots/iCubGazeboV2_7/model.urdf", {{"iCub", "icub/iCub"}}},
      {"anymal_b/urdf/anymal.urdf", {{"anymal_b_simple_description", "anymal_b"}}},
      {"jaxon/urdf/jaxon_jvrc.urdf", {{"jaxon_description", "jaxon"}}},
  };
}

LoadOptions optionsFor(const SharedRobot& r, const std::string& shared) {
  LoadOptions o;
  for (const auto& [k, v] : r.packages) o.package_paths[k] = shared + "/" + v;
  return o;
}

void expectMatchesIndependentCount(const Model& m, const std::string& urdf) {
  const IndependentCount c = countUrdf(urdf);
  EXPECT_EQ(m.urdf.links, c.links);
  EXPECT_EQ(static_cast<int>(m.frames.size()), c.links);
  EXPECT_EQ(m.nj(), c.dof);
  EXPECT_EQ(m.nbody(), c.dof + 1);
  EXPECT_EQ(m.urdf.joints_by_type, c.by_type);
  EXPECT_NEAR(m.totalMass(), c.mass, 1e-9 * c.mass);
  Data d(m);
  const Vec3 com = centerOfMass(m, d, m.neutral());
  EXPECT_LT((com - c.com).norm(), 1e-9) << "simplan " << com.transpose() << " vs " << c.com.transpose();
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("simplan_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

// --- tests --------------------------------------------------------------------------------------

TEST(RobotLoader, BundledRobotsMatchIndependentCount) {
  for (const auto& name : test::bundledRobots()) {
    SCOPED_TRACE(name);
    const Model m = loadRobot(name);
    expectMatchesIndependentCount(m, m.urdf_path);
    EXPECT_TRUE(m.warnings.empty()) << m.warnings.front();
  }
}

TEST(RobotLoader, SharedRobotsLoadWithIndependentCountsOrFailWithOneLine) {
  const std::string shared = test::sharedRobotsDir();
  if (shared.empty()) GTEST_SKIP() << "../shared/robots is absent";
  for (const auto& r : sharedRobots()) {
    SCOPED_TRACE(r.urdf);
    const std::string path = shared + "/" + r.urdf;
    const LoadOptions o = optionsFor(r, shared);
    try {
      const Model m = loadRobot(path, o);
      expectMatchesIndependentCount(m, path);
      EXPECT_GT(m.nvertex(), 0);
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      // Only JAXON may fail, because its meshes were left out on purpose; the line names the file.
      EXPECT_NE(r.urdf.find("jaxon"), std::string::npos) << msg;
      EXPECT_NE(msg.find("collision mesh not found"), std::string::npos) << msg;
      EXPECT_NE(msg.find(".dae"), std::string::npos) << msg;
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      // With the meshes waived it loads for dynamics, and the counts still hold.
      LoadOptions waived = o;
      waived.ignore_missing_meshes = true;
      const Model m = loadRobot(path, waived);
      expectMatchesIndependentCount(m, path);
      EXPECT_FALSE(m.warnings.empty());
    }
  }
}

TEST(RobotLoader, MeshVerticesAreHullVerticesOfTheScaledMesh) {
  const std::string shared = test::sharedRobotsDir();
  if (shared.empty()) GTEST_SKIP() << "../shared/robots is absent";
  // iCub's meshes are in millimetres with scale 0.001: the vertices of a link must be of link size.
  LoadOptions o;
  o.package_paths["iCub"] = shared + "/icub/iCub";
  const Model m = loadRobot(shared + "/icub/iCub/robots/iCubGazeboV2_7/model.urdf", o);
  for (const Body& b : m.bodies) EXPECT_LT(b.bound.radius, 0.5) << b.name;
  // TALOS mirrors left meshes with scale 1 -1 1: the left and right legs' vertices are mirror images.
  LoadOptions t;
  t.package_paths["talos_data"] = shared + "/talos";
  const Model talos = loadRobot(shared + "/talos/urdf/talos_reduced.urdf", t);
  const int l = talos.bodyIndex("leg_left_4_link"), r = talos.bodyIndex("leg_right_4_link");
  ASSERT_GE(l, 0);
  ASSERT_GE(r, 0);
  Data d(talos);
  forwardKinematics(talos, d, talos.neutral());
  double worst = 0;
  for (int i = talos.bodies[l].vertex_begin; i < talos.bodies[l].vertex_end; ++i) {
    Vec3 x = d.oMb[l] * talos.vertices[i];
    x.y() = -x.y();
    double best = 1e9;
    for (int k = talos.bodies[r].vertex_begin; k < talos.bodies[r].vertex_end; ++k)
      best = std::min(best, (d.oMb[r] * talos.vertices[k] - x).norm());
    worst = std::max(worst, best);
  }
  EXPECT_LT(worst, 0.01);
}

// geometry.max_vertices on a mesh robot: every link keeps min(budget, its own count), a per-link
// budget wins over the robot's, the kept vertices are the link's own (a subset of the full load's),
// and nothing else about the model changes.
// geometry.add samples a primitive into a link's contact vertices as the URDF's own collision
// elements are: a sphere added to humanoid32's shank where its knee pad sits (a URDF link on a
// fixed joint, merged into the same body) gives exactly the knee pad's vertices.
TEST(RobotLoader, AnAddedShapeGivesTheVerticesOfTheSameShapeInTheUrdf) {
  const std::string urdf = std::string(SIMPLAN_SOURCE_DIR) + "/problems/robots/humanoid32/humanoid32.urdf";
  const std::string dir = test::freshTempDir("RobotLoader", "geometry_add");
  const std::string ov = dir + "/h.yaml", base = dir + "/base.yaml";
  // One spacing everywhere (humanoid32's own overlay samples the pads finer than the shanks).
  std::ofstream(base) << "urdf: " << urdf << "\ngeometry:\n  spacing: 0.03\n";
  // The knee pad: <sphere radius="0.055"/> at xyz="0.045 0 -0.06" of l_shank.
  std::ofstream(ov) << "urdf: " << urdf << "\ngeometry:\n  spacing: 0.03\n  add:\n    - {link: l_shank, sphere: 0.055, position: [0.045, 0, -0.06]}\n";
  const Model bare = loadRobot(base), added = loadRobot(ov);
  const auto verticesOf = [](const Model& m, const std::string& frame) {
    std::vector<Vec3> out;
    for (int v = 0; v < m.nvertex(); ++v)
      if (m.frames[m.vertex_frame[v]].name == frame) out.push_back(m.vertices[v]);
    return out;
  };
  const std::vector<Vec3> pad = verticesOf(bare, "l_knee_pad"), before = verticesOf(bare, "l_shank"),
                          after = verticesOf(added, "l_shank");
  ASSERT_GT(pad.size(), 10u);
  ASSERT_EQ(after.size(), before.size() + pad.size());
  EXPECT_EQ(added.nvertex(), bare.nvertex() + static_cast<int>(pad.size()));
  // The loader orders a body's vertices by cluster, so compare as sets.
  const auto in = [](const std::vector<Vec3>& set, const Vec3& p) {
    return std::any_of(set.begin(), set.end(), [&](const Vec3& a) { return (a - p).norm() < 1e-12; });
  };
  for (const Vec3& p : pad) EXPECT_TRUE(in(after, p)) << p.transpose();
  for (const Vec3& p : before) EXPECT_TRUE(in(after, p)) << p.transpose();
  // A rotation turns a box about its own centre; a cylinder's axis is z, as in URDF.
  std::ofstream(ov) << "urdf: " << urdf << "\ngeometry:\n  spacing: 0.03\n  add:\n    - {link: l_shank, cylinder: [0.05, 0.3], rotation: [1.5707963267948966, 0, 0]}\n";
  const std::vector<Vec3> cyl = verticesOf(loadRobot(ov), "l_shank");
  ASSERT_GT(cyl.size(), before.size());
  Vec3 extent = Vec3::Zero();
  for (const Vec3& p : cyl)
    if (!in(before, p)) extent = extent.cwiseMax(p.cwiseAbs());
  EXPECT_NEAR(extent.y(), 0.15, 1e-9);  // the 0.3 m axis along the shank's y
  EXPECT_NEAR(extent.z(), 0.05, 0.002);  // the radius across, up to the ring sampling
  EXPECT_LE(extent.x(), 0.05 + 1e-12);
  // Bad shapes name the line and the key.
  for (const auto& [body, where] : std::vector<std::pair<std::string, std::string>>{
           {"    - {link: l_shin, sphere: 0.05}", ":4: 'geometry.add': no link named 'l_shin'"},
           {"    - {link: l_shank, sphere: 0.05, box: [1, 1, 1]}", ":4: 'geometry.add[0]': give exactly one of"},
           {"    - {link: l_shank, cylinder: [0.05]}", ":4: 'geometry.add[0].cylinder': expected 2 numbers"},
           {"    - {link: l_shank, sphere: -1}", ":4: 'geometry.add[0].sphere': must be positive"},
           {"    - {sphere: 0.05}", ":4: 'geometry.add[0].link': missing"}}) {
    std::ofstream(ov) << "urdf: " << urdf << "\ngeometry:\n  add:\n" << body << "\n";  // line 4: the shape
    const std::string e = test::errorOf([&] { loadRobot(ov); });
    EXPECT_NE(e.find(ov + where), std::string::npos) << e;
  }
}

TEST(RobotLoader, MaxVerticesKeepsASubsetOfEachLinkWithinItsBudget) {
  const std::string shared = test::sharedRobotsDir();
  if (shared.empty()) GTEST_SKIP() << "../shared/robots is absent";
  const std::string g1 = shared + "/unitree_g1/robots/g1_description/g1_29dof_rev_1_0.urdf";
  const Model full = loadRobot(g1);
  LoadOptions o;
  o.max_vertices = 40;
  const Model cut = loadRobot(g1, o);
  ASSERT_EQ(cut.frames.size(), full.frames.size());
  EXPECT_EQ(cut.totalMass(), full.totalMass());
  int reduced = 0;
  for (size_t f = 0; f < full.frames.size(); ++f) {
    std::vector<Vec3> all, kept;
    for (int v = 0; v < full.nvertex(); ++v)
      if (full.vertex_frame[v] == static_cast<int>(f)) all.push_back(full.vertices[v]);
    for (int v = 0; v < cut.nvertex(); ++v)
      if (cut.vertex_frame[v] == static_cast<int>(f)) kept.push_back(cut.vertices[v]);
    const std::string& name = full.frames[f].name;
    EXPECT_EQ(cut.frames[f].geometry_vertices, static_cast<int>(all.size())) << name;
    EXPECT_EQ(kept.size(), std::min<size_t>(all.size(), 40)) << name;
    for (const Vec3& k : kept)
      EXPECT_TRUE(std::any_of(all.begin(), all.end(), [&](const Vec3& a) { return a == k; })) << name;
    if (all.size() > 40) {
      ++reduced;
      EXPECT_GT(cut.frames[f].decimation_coverage, 0) << name;
    } else {
      EXPECT_EQ(cut.frames[f].decimation_coverage, 0) << name;
    }
  }
  EXPECT_GT(reduced, 10);  // G1's mesh links have hundreds to thousands of hull vertices

  // A link's own budget applies to the links it matches, the robot's to the rest.
  const std::string dir = test::freshTempDir("RobotLoader", "max_vertices");
  const std::string ov = dir + "/g1.yaml";
  std::ofstream(ov) << "urdf: " << g1 << "\ngeometry:\n  max_vertices: 100\n  link_max_vertices: {\"*_knee_link\": 12}\n";
  const Model mixed = loadRobot(ov);
  for (size_t f = 0; f < mixed.frames.size(); ++f) {
    int n = 0;
    for (int v = 0; v < mixed.nvertex(); ++v) n += mixed.vertex_frame[v] == static_cast<int>(f);
    const int budget = mixed.frames[f].name.ends_with("_knee_link") ? 12 : 100;
    EXPECT_EQ(n, std::min(budget, mixed.frames[f].geometry_vertices)) << mixed.frames[f].name;
  }
}

TEST(RobotLoader, FixedJointsMergeInertiaByParallelAxisTheorem) {
  // Two point-like masses on a fixed joint: the merged body has the closed-form CoM and inertia.
  const std::string urdf = writeTemp("merge.urdf", R"(<robot name="m">
  <link name="a"><inertial><mass value="2"/><origin xyz="0 0 0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><origin xyz="0 0 0"/>
    <inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0.3 0 0" rpy="0 0 1"/></joint>
</robot>)");
  const Model m = loadRobot(urdf);
  ASSERT_EQ(m.nbody(), 1);
  EXPECT_EQ(m.frames.size(), 2u);
  EXPECT_NEAR(m.bodies[0].mass, 3.0, 1e-15);
  EXPECT_NEAR(m.bodies[0].com.x(), 0.1, 1e-15);
  // About the merged CoM: Iyy = Izz = 0.03 + 2*0.1^2 + 1*0.2^2, Ixx = 0.03.
  EXPECT_NEAR(m.bodies[0].inertia(0, 0), 0.03, 1e-15);
  EXPECT_NEAR(m.bodies[0].inertia(1, 1), 0.03 + 0.02 + 0.04, 1e-14);
  EXPECT_NEAR(m.bodies[0].inertia(2, 2), 0.03 + 0.02 + 0.04, 1e-14);
  EXPECT_NEAR(m.frames[1].placement.p.x(), 0.3, 1e-15);
}

TEST(RobotLoader, CapsulesAreSampledAsCapsules) {
  const std::string urdf = writeTemp("capsule.urdf", R"(<robot name="c">
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><capsule radius="0.05" length="0.4"/></geometry></collision></link>
</robot>)");
  LoadOptions o;
  o.vertex_spacing = 0.02;
  const Model m = loadRobot(urdf, o);
  ASSERT_GT(m.nvertex(), 0);
  double zmax = 0;
  for (const Vec3& v : m.vertices) {
    zmax = std::max(zmax, v.z());
    const double axial = std::clamp(v.z(), -0.2, 0.2);
    EXPECT_NEAR((v - Vec3(0, 0, axial)).norm(), 0.05, 1e-9);
  }
  EXPECT_GT(zmax, 0.24);  // hemispherical ends reach beyond the cylinder
}

TEST(RobotLoader, PackagePathsResolveFromRosPackagePath) {
  const std::string shared = test::sharedRobotsDir();
  if (shared.empty()) GTEST_SKIP() << "../shared/robots is absent";
  // A ROS-style folder holding a package folder named like the package.
  const fs::path root = fs::temp_directory_path() / ("simplan_rpp_" + std::to_string(::getpid()));
  fs::create_directories(root);
  fs::remove(root / "talos_data");
  fs::create_directory_symlink(shared + "/talos", root / "talos_data");
  const std::string urdf = shared + "/talos/urdf/talos_reduced.urdf";
  EXPECT_NE(test::errorOf([&] { loadRobot(urdf); }).find("unknown package"), std::string::npos);
  ::setenv("ROS_PACKAGE_PATH", ("/nonexistent:" + root.string()).c_str(), 1);
  EXPECT_NO_THROW(loadRobot(urdf));
  ::unsetenv("ROS_PACKAGE_PATH");
  fs::remove_all(root);
}

TEST(RobotLoader, MimicJointsAreKeptAndLinked) {
  const std::string shared = test::sharedRobotsDir();
  if (shared.empty()) GTEST_SKIP() << "../shared/robots is absent";
  LoadOptions o;
  o.package_paths["talos_data"] = shared + "/talos";
  const Model m = loadRobot(shared + "/talos/urdf/talos_full_v2.urdf", o);
  int mimics = 0;
  for (const Joint& j : m.joints)
    if (j.mimic_of >= 0) {
      ++mimics;
      EXPECT_NE(j.mimic_of, m.jointIndex(j.name));
    }
  EXPECT_EQ(mimics, m.urdf.mimic_joints);
  EXPECT_GT(mimics, 0);
}

TEST(RobotLoader, BadInputGivesErrorsWithFileAndLine) {
  const std::string broken = writeTemp("broken.urdf", "<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n");
  std::string e = test::errorOf([&] { loadRobot(broken); });
  EXPECT_NE(e.find(broken + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed XML"), std::string::npos) << e;

  e = test::errorOf([&] { loadRobot("/nonexistent/robot.urdf"); });
  EXPECT_NE(e.find("/nonexistent/robot.urdf"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;

  const std::string massless = writeTemp("massless.urdf", R"(<robot name="x">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"/>
  <joint name="ab" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)");
  e = test::errorOf([&] { loadRobot(massless); });
  EXPECT_NE(e.find(massless + ":4"), std::string::npos) << e;
  EXPECT_NE(e.find("moves no mass"), std::string::npos) << e;

  const std::string missing_mesh = writeTemp("nomesh.urdf", R"(<robot name="x">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry><mesh filename="does_not_exist.stl"/></geometry></collision>
    <visual><geometry><mesh filename="also_missing.stl"/></geometry></visual></link>
</robot>)");
  e = test::errorOf([&] { loadRobot(missing_mesh); });
  EXPECT_NE(e.find(missing_mesh + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("does_not_exist.stl"), std::string::npos) << e;
  LoadOptions waive;
  waive.ignore_missing_meshes = true;
  const Model m = loadRobot(missing_mesh, waive);
  EXPECT_EQ(m.warnings.size(), 2u);  // the collision mesh, and the visual mesh
}

TEST(RobotLoader, OverlayErrorsNameFileLineAndKey) {
  const std::string urdf = writeTemp("ov.urdf", R"(<robot name="x">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>)");
  auto overlay = [&](const std::string& body) { return writeTemp("ov.yaml", "urdf: ov.urdf\n" + body); };

  std::string f = overlay("joints:\n  default: {kp: 10, kdd: 1}\n");
  std::string e = test::errorOf([&] { loadRobot(f); });
  EXPECT_NE(e.find(f + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("joints.default.kdd"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;

  f = overlay("geometry:\n  spacing: fast\n");
  e = test::errorOf([&] { loadRobot(f); });
  EXPECT_NE(e.find(f + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("geometry.spacing"), std::string::npos) << e;

  f = overlay("joints:\n  \"knee*\": {kp: 1}\n");
  e = test::errorOf([&] { loadRobot(f); });
  EXPECT_NE(e.find(f + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("matches no moving joint"), std::string::npos) << e;

  f = overlay("postures:\n  stand:\n    j1: 2.0\n");
  e = test::errorOf([&] { loadRobot(f); });
  EXPECT_NE(e.find(f + ":4"), std::string::npos) << e;
  EXPECT_NE(e.find("outside the joint's limits"), std::string::npos) << e;

  f = overlay("feet: {left: a, right: nope}\n");
  e = test::errorOf([&] { loadRobot(f); });
  EXPECT_NE(e.find("feet.right"), std::string::npos) << e;

  f = overlay("geometry:\n  max_vertices: 0\n");
  e = test::errorOf([&] { loadRobot(f); });
  EXPECT_NE(e.find(f + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("geometry.max_vertices"), std::string::npos) << e;

  f = overlay("geometry:\n  link_max_vertices: {\"arm*\": 8}\n");
  e = test::errorOf([&] { loadRobot(f); });
  EXPECT_NE(e.find(f + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("geometry.link_max_vertices.arm*"), std::string::npos) << e;
  EXPECT_NE(e.find("matches no link"), std::string::npos) << e;

  f = overlay("joints:\n  default: {kp: 10, limit_kp: -1}\n");
  e = test::errorOf([&] { loadRobot(f); });
  EXPECT_NE(e.find(f + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("joints.default.limit_kp"), std::string::npos) << e;

  f = overlay("joints: [1, 2\n");
  e = test::errorOf([&] { loadRobot(f); });
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;

  // A good overlay applies: defaults first, then patterns.
  f = overlay("joints:\n  default: {kp: 10, kd: 1, armature: 0.5}\n  \"j*\": {kp: 20}\npostures:\n  p: {j1: 0.5}\n");
  const Model m = loadRobot(f);
  EXPECT_EQ(m.joints[0].kp, 20);
  EXPECT_EQ(m.joints[0].kd, 1);
  EXPECT_EQ(m.joints[0].armature, 0.5);
  EXPECT_EQ(m.postures.at("p")[0], 0.5);
  // The stop follows the final gains unless a rule gives it.
  EXPECT_EQ(m.joints[0].limit_kp, 10 * 20);
  EXPECT_NEAR(m.joints[0].limit_kd, std::sqrt(10.0) * 1, 1e-12);
  f = overlay("joints:\n  default: {kp: 10, kd: 1, limit_kp: 0, limit_kd: 0}\n");
  EXPECT_EQ(loadRobot(f).joints[0].limit_kp, 0);
  EXPECT_EQ(loadRobot(f).joints[0].limit_kd, 0);
}

TEST(RobotLoader, MirrorSignsFollowJointAxes) {
  const Model m = loadRobot("humanoid32");
  int pairs = 0;
  for (const Joint& j : m.joints) {
    ASSERT_GE(j.mirror, 0) << j.name;
    const Joint& o = m.joints[j.mirror];
    EXPECT_EQ(o.mirror, m.jointIndex(j.name));
    if (j.mirror != m.jointIndex(j.name)) ++pairs;
    // Pitch joints (axis along y) mirror with +1; roll and yaw with -1.
    Data d(m);
    forwardKinematics(m, d, m.neutral());
    const Vec3 a = d.oMb[j.body].R * m.bodies[j.body].axis;
    const double expected = std::abs(a.y()) > 0.9 ? 1.0 : -1.0;
    EXPECT_EQ(j.mirror_sign, expected) << j.name;
  }
  EXPECT_GE(pairs, 24);
}

}  // namespace
}  // namespace simplan
