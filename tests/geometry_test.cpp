// Tests for mesh reading, convex hulls and primitive sampling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "simplan/error.hpp"
#include "simplan/geometry.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using simplan::Vec3;
using namespace simplan::geometry;

namespace {

constexpr double kPi = std::numbers::pi;

// Each test writes its files into its own directory, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("simplan_geometry_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    fs::create_directories(dir_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }

 private:
  fs::path dir_;
};

void appendU32(std::string& s, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
}
void appendF32(std::string& s, float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof(bits));
  appendU32(s, bits);
}

std::string binaryStl(const std::string& header, const std::vector<std::array<Vec3, 3>>& triangles) {
  std::string s = header;
  s.resize(80, ' ');
  appendU32(s, static_cast<std::uint32_t>(triangles.size()));
  for (const auto& tri : triangles) {
    for (int k = 0; k < 3; ++k) appendF32(s, 0.0f);
    for (const Vec3& v : tri)
      for (int k = 0; k < 3; ++k) appendF32(s, static_cast<float>(v[k]));
    s.append(2, '\0');
  }
  return s;
}

// Messages must name the file (and, when given, the line) so a user can find the problem.
template <typename F>
std::string errorMessage(F&& f) {
  try {
    f();
  } catch (const simplan::Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected simplan::Error";
  return "";
}

std::vector<Vec3> triangleCorners(const TriangleMesh& m, size_t t) {
  return {m.vertices[m.triangles[t][0]], m.vertices[m.triangles[t][1]], m.vertices[m.triangles[t][2]]};
}

std::string robotsDir() { return std::string(SIMPLAN_SOURCE_DIR) + "/../shared/robots"; }

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Mesh reading

TEST(MeshIo, BinaryStlWithSolidHeaderIsReadAsBinary) {
  TempDir tmp;
  const std::vector<std::array<Vec3, 3>> tris = {
      {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0)},
      {Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0.5)},
  };
  const std::string path = tmp.write("part.STL", binaryStl("solid part exported by SolidWorks", tris));
  const TriangleMesh m = readMesh(path);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.vertices.size(), 4u);  // shared corners merged
  for (size_t t = 0; t < 2; ++t) {
    const auto c = triangleCorners(m, t);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(c[k], tris[t][k].cast<float>().cast<double>());
  }
}

TEST(MeshIo, AsciiStlCaseInsensitiveWithCrlf) {
  TempDir tmp;
  const std::string text =
      "solid demo\r\n"
      "  facet normal 0 0 1\r\n"
      "    outer loop\r\n"
      "      vertex 0 0 0\r\n"
      "      VERTEX 1.5 0 0\r\n"
      "      vertex 1.5 2e0 0\r\n"
      "    endloop\r\n"
      "  endfacet\r\n"
      "  FACET NORMAL 0 0 1\r\n"
      "    OUTER LOOP\r\n"
      "      Vertex 0 0 0\r\n"
      "      Vertex 1.5 2 0\r\n"
      "      Vertex -0.25 2 +1\r\n"
      "    ENDLOOP\r\n"
      "  ENDFACET\r\n"
      "endsolid demo\r\n";
  const TriangleMesh m = readMesh(tmp.write("demo.stl", text));
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_EQ(triangleCorners(m, 0)[1], Vec3(1.5, 0, 0));
  EXPECT_EQ(triangleCorners(m, 1)[2], Vec3(-0.25, 2, 1));
}

TEST(MeshIo, ObjFaceFormatsAndNegativeIndices) {
  TempDir tmp;
  const std::string text =
      "# test\n"
      "mtllib x.mtl\n"
      "o thing\n"
      "v 0 0 0\n"
      "v 1 0 0 1.0\n"          // w
      "v 1 1 0 0.5 0.5 0.5\n"  // colour
      "v 0 1 0\r\n"
      "vt 0 0\n"
      "vn 0 0 1\n"
      "f 1 2 3\n"
      "f 1/1 3/1 4/1\n"
      "f 1/1/1 2/1/1 4/1/1\n"
      "f 2//1 3//1 4//1\n"
      "v 0 0 2\n"
      "f -5 -4 -3 -1\n"  // quad of vertices 1, 2, 3, 5: two fan triangles
      "usemtl m\n"
      "s off\n"
      "l 1 2\n";
  const TriangleMesh m = readMesh(tmp.write("thing.OBJ", text));
  ASSERT_EQ(m.vertices.size(), 5u);
  EXPECT_EQ(m.vertices[1], Vec3(1, 0, 0));
  EXPECT_EQ(m.vertices[2], Vec3(1, 1, 0));
  const std::vector<std::array<int, 3>> expected = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}, {0, 1, 2}, {0, 2, 4}};
  EXPECT_EQ(m.triangles, expected);
}

TEST(MeshIo, ColladaThroughAssimpAppliesNodeTransformAndUnits) {
  TempDir tmp;
  // A 1 x 2 x 3 box in centimetres, Z up, placed by its node at (10, 20, 30) cm.
  const std::string dae = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="centimeter" meter="0.01"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="box" name="box">
      <mesh>
        <source id="box-pos">
          <float_array id="box-pos-array" count="24">0 0 0 1 0 0 1 2 0 0 2 0 0 0 3 1 0 3 1 2 3 0 2 3</float_array>
          <technique_common>
            <accessor source="#box-pos-array" count="8" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="box-vtx"><input semantic="POSITION" source="#box-pos"/></vertices>
        <triangles count="12">
          <input semantic="VERTEX" source="#box-vtx" offset="0"/>
          <p>0 2 1 0 3 2 4 5 6 4 6 7 0 1 5 0 5 4 1 2 6 1 6 5 2 3 7 2 7 6 3 0 4 3 4 7</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="n" name="n"><translate>10 20 30</translate><instance_geometry url="#box"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
  const TriangleMesh m = readMesh(tmp.write("box.dae", dae));
  EXPECT_EQ(m.triangles.size(), 12u);
  ASSERT_EQ(m.vertices.size(), 8u);
  Vec3 lo = m.vertices[0], hi = m.vertices[0];
  for (const Vec3& v : m.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  // Units converted to metres; up_axis ignored (z stays z).
  EXPECT_LT((lo - Vec3(0.10, 0.20, 0.30)).norm(), 1e-6);
  EXPECT_LT((hi - Vec3(0.11, 0.22, 0.33)).norm(), 1e-6);
}

TEST(MeshIo, ErrorsNameTheFile) {
  TempDir tmp;
  const std::string missing = tmp.path("no_such_mesh.stl");
  EXPECT_NE(errorMessage([&] { readMesh(missing); }).find(missing), std::string::npos);
  const std::string missingDae = tmp.path("no_such_mesh.dae");
  EXPECT_NE(errorMessage([&] { readMesh(missingDae); }).find(missingDae), std::string::npos);

  const std::vector<std::array<Vec3, 3>> tris(3, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)});
  std::string bytes = binaryStl("binary", tris);
  bytes.resize(bytes.size() - 7);
  const std::string truncated = tmp.write("truncated.stl", bytes);
  const std::string msg = errorMessage([&] { readMesh(truncated); });
  EXPECT_NE(msg.find(truncated), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;

  // With a "solid" header the size mismatch falls back to ASCII parsing, which must fail, not return
  // part of the mesh.
  std::string solidBytes = binaryStl("solid looks like text", tris);
  solidBytes.resize(solidBytes.size() - 7);
  const std::string truncatedSolid = tmp.write("truncated_solid.stl", solidBytes);
  EXPECT_NE(errorMessage([&] { readMesh(truncatedSolid); }).find(truncatedSolid), std::string::npos);

  const std::string tooShort = tmp.write("short.stl", "abc");
  EXPECT_NE(errorMessage([&] { readMesh(tooShort); }).find(tooShort), std::string::npos);

  const std::string emptyStl = tmp.write("empty.stl", binaryStl("binary", {}));
  EXPECT_NE(errorMessage([&] { readMesh(emptyStl); }).find(emptyStl), std::string::npos);
}

TEST(MeshIo, ErrorsNameTheLine) {
  TempDir tmp;
  const std::string nanObj = tmp.write("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n");
  EXPECT_NE(errorMessage([&] { readMesh(nanObj); }).find(nanObj + ":3:"), std::string::npos);
  const std::string infStl = tmp.write("inf.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                                                  "vertex inf 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n");
  EXPECT_NE(errorMessage([&] { readMesh(infStl); }).find(infStl + ":5:"), std::string::npos);
  const std::string badIndex = tmp.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n");
  EXPECT_NE(errorMessage([&] { readMesh(badIndex); }).find(badIndex + ":5:"), std::string::npos);
  const std::string badNeg = tmp.write("badneg.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n");
  EXPECT_NE(errorMessage([&] { readMesh(badNeg); }).find(badNeg + ":3:"), std::string::npos);
  const std::string noFaces = tmp.write("nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  EXPECT_NE(errorMessage([&] { readMesh(noFaces); }).find(noFaces), std::string::npos);
  const std::string garbage = tmp.write("garbage.stl", "solid x\nfacet normal 0 0 1\nhello\n");
  EXPECT_NE(errorMessage([&] { readMesh(garbage); }).find(garbage + ":3:"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------------
// Convex hull

namespace {

void expectValidHull(const ConvexHull& hull, const std::vector<Vec3>& input) {
  ASSERT_EQ(hull.faces.size(), hull.planes.size());
  for (const Vec3& v : hull.vertices)
    EXPECT_NE(std::find(input.begin(), input.end(), v), input.end()) << "hull vertex is not an input point";
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& v : hull.vertices) centroid += v;
  centroid /= static_cast<double>(hull.vertices.size());
  for (size_t f = 0; f < hull.faces.size(); ++f) {
    const auto& face = hull.faces[f];
    for (int i : face) ASSERT_TRUE(i >= 0 && i < static_cast<int>(hull.vertices.size()));
    const Vec3 a = hull.vertices[face[0]], b = hull.vertices[face[1]], c = hull.vertices[face[2]];
    const Vec3 winding = (b - a).cross(c - a);
    EXPECT_GT(winding.dot(a - centroid), 0) << "face " << f << " is wound inward";
    const Vec3 n = hull.planes[f].head<3>();
    EXPECT_NEAR(n.norm(), 1.0, 1e-12);
    EXPECT_GT(n.dot(winding), 0);
    for (const Vec3& p : input) EXPECT_LE(n.dot(p), hull.planes[f][3] + 1e-12);
  }
}

std::vector<Vec3> cubeCorners(double half) {
  std::vector<Vec3> c;
  for (int i = 0; i < 8; ++i) c.emplace_back(i & 1 ? half : -half, i & 2 ? half : -half, i & 4 ? half : -half);
  return c;
}

}  // namespace

TEST(ConvexHull, CubeWithInteriorPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.499, 0.499);
  std::vector<Vec3> pts;
  for (int i = 0; i < 200; ++i) pts.emplace_back(u(rng), u(rng), u(rng));
  const auto corners = cubeCorners(0.5);
  pts.insert(pts.begin() + 50, corners.begin(), corners.begin() + 4);
  pts.insert(pts.end(), corners.begin() + 4, corners.end());
  pts.push_back(corners[0]);  // a duplicate

  const ConvexHull hull = convexHull(pts);
  ASSERT_EQ(hull.vertices.size(), 8u);
  for (const Vec3& c : corners) EXPECT_NE(std::find(hull.vertices.begin(), hull.vertices.end(), c), hull.vertices.end());
  EXPECT_EQ(hull.faces.size(), 12u);
  expectValidHull(hull, pts);

  const ConvexHull again = convexHull(pts);
  EXPECT_EQ(again.vertices, hull.vertices);
  EXPECT_EQ(again.faces, hull.faces);
  EXPECT_EQ(again.planes, hull.planes);
}

TEST(ConvexHull, RandomCloud) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0, 1);
  std::vector<Vec3> pts;
  for (int i = 0; i < 2000; ++i) pts.emplace_back(3 * g(rng), g(rng), 0.2 * g(rng) + 5);
  const ConvexHull hull = convexHull(pts);
  EXPECT_GE(hull.vertices.size(), 4u);
  EXPECT_EQ(hull.faces.size(), 2 * hull.vertices.size() - 4);  // Euler, triangulated sphere
  expectValidHull(hull, pts);
}

TEST(ConvexHull, Tetrahedron) {
  const std::vector<Vec3> pts = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
  const ConvexHull hull = convexHull(pts);
  EXPECT_EQ(hull.vertices, pts);
  EXPECT_EQ(hull.faces.size(), 4u);
  expectValidHull(hull, pts);
}

TEST(ConvexHull, CoplanarGivesPolygonCorners) {
  // A tilted square grid: only its 4 corners are extreme.
  const Vec3 origin(1, 2, 3), e1 = Vec3(1, 1, 0).normalized(), e2 = Vec3(-1, 1, 1).normalized();
  std::vector<Vec3> pts;
  for (int i = 0; i <= 4; ++i)
    for (int j = 0; j <= 4; ++j) pts.push_back(origin + 0.25 * i * e1 + 0.25 * j * e2);
  const ConvexHull hull = convexHull(pts);
  EXPECT_TRUE(hull.faces.empty());
  EXPECT_TRUE(hull.planes.empty());
  ASSERT_EQ(hull.vertices.size(), 4u);
  for (const Vec3& c : {pts[0], pts[4], pts[20], pts[24]})
    EXPECT_NE(std::find(hull.vertices.begin(), hull.vertices.end(), c), hull.vertices.end());

  const std::vector<Vec3> triangle = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  const ConvexHull tri = convexHull(triangle);
  EXPECT_EQ(tri.vertices.size(), 3u);
  EXPECT_TRUE(tri.faces.empty());
}

TEST(ConvexHull, ColinearGivesEndPoints) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 10; ++i) pts.push_back(Vec3(1, 1, 1) + (i * 7 % 10) * Vec3(0.1, -0.2, 0.3));
  const ConvexHull hull = convexHull(pts);
  EXPECT_TRUE(hull.faces.empty());
  ASSERT_EQ(hull.vertices.size(), 2u);
  // The end points are the inputs with multiples 0 (i = 0) and 9 (i = 7): compare with those very
  // doubles, since recomputing them may round differently (FMA contraction).
  const Vec3 a = pts[0], b = pts[7];
  EXPECT_TRUE((hull.vertices[0] == a && hull.vertices[1] == b) || (hull.vertices[0] == b && hull.vertices[1] == a));

  const ConvexHull two = convexHull({Vec3(0, 0, 0), Vec3(1, 2, 3)});
  EXPECT_EQ(two.vertices.size(), 2u);
  EXPECT_TRUE(two.faces.empty());
}

TEST(ConvexHull, IdenticalAndEmpty) {
  const ConvexHull one = convexHull(std::vector<Vec3>(5, Vec3(0.5, -1, 2)));
  ASSERT_EQ(one.vertices.size(), 1u);
  EXPECT_EQ(one.vertices[0], Vec3(0.5, -1, 2));
  EXPECT_TRUE(one.faces.empty());
  EXPECT_TRUE(convexHull({}).vertices.empty());
}

TEST(ConvexHull, RejectsNonFinite) {
  EXPECT_THROW(convexHull({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, NAN, 0), Vec3(0, 0, 1)}), simplan::Error);
}

// ---------------------------------------------------------------------------------------------------
// Primitive sampling. Counts are recomputed here straight from the documented formulas.

namespace {

int cl(double x) { return static_cast<int>(std::ceil(x - 1e-9)); }

size_t boxCount(const Vec3& s, double h) {
  const long nx = std::max(1, cl(s.x() / h)), ny = std::max(1, cl(s.y() / h)), nz = std::max(1, cl(s.z() / h));
  return static_cast<size_t>((nx + 1) * (ny + 1) * (nz + 1) - (nx - 1) * (ny - 1) * (nz - 1));
}
size_t sphereCount(double r, double h) { return r < h / 2 ? 1 : std::max(12, cl(4 * kPi * r * r / (h * h))); }
size_t sideCount(double r, double L, double h) {
  return static_cast<size_t>((std::max(1, cl(L / h)) + 1) * std::max(8, cl(2 * kPi * r / h)));
}
size_t cylinderCount(double r, double L, double h) {
  const int nr = std::max(1, cl(r / h));
  size_t cap = 1;
  for (int m = 1; m <= nr - 1; ++m) cap += std::max(6, cl(2 * kPi * r * m / (nr * h)));
  return sideCount(r, L, h) + 2 * cap;
}
size_t capsuleCount(double r, double L, double h) {
  return sideCount(r, L, h) + 2 * static_cast<size_t>(std::max(6, cl(2 * kPi * r * r / (h * h))));
}

double distanceToSegmentZ(const Vec3& p, double halfLength) {
  const double z = std::clamp(p.z(), -halfLength, halfLength);
  return (p - Vec3(0, 0, z)).norm();
}

double maxNearestNeighbourGap(const std::vector<Vec3>& pts) {
  double worst = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    double best = INFINITY;
    for (size_t j = 0; j < pts.size(); ++j)
      if (j != i) best = std::min(best, (pts[i] - pts[j]).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace

TEST(PrimitiveSampling, BoxCountsAndSurface) {
  const double eps = 1e-12;
  for (const auto& [size, h] : std::vector<std::pair<Vec3, double>>{{Vec3(0.3, 0.2, 0.1), 0.1},
                                                                    {Vec3(1, 1, 1), 0.3},
                                                                    {Vec3(0.05, 0.4, 0.01), 0.02},
                                                                    {Vec3(0.01, 0.01, 0.01), 0.5},
                                                                    {Vec3(0.3, 0.0, 0.7), 0.1}}) {
    const auto pts = sampleBox(size, h);
    EXPECT_EQ(pts.size(), boxCount(size, h)) << size.transpose() << " h " << h;
    for (const Vec3& p : pts) {
      const Vec3 excess = p.cwiseAbs() - size / 2;
      EXPECT_LE(excess.maxCoeff(), eps);
      EXPECT_GE(excess.maxCoeff(), -eps) << "not on the surface: " << p.transpose();
    }
  }
  // 0.9 / 0.03 is 30.000000000000004 in doubles: a plain ceil would give 31 divisions instead of 30.
  EXPECT_EQ(sampleBox(Vec3(0.9, 0.9, 0.9), 0.03).size(), 31u * 31 * 31 - 29 * 29 * 29);
}

TEST(PrimitiveSampling, SphereCountsSurfaceAndCoverage) {
  for (const auto& [r, h] : std::vector<std::pair<double, double>>{{0.1, 0.02}, {0.05, 0.04}, {1.0, 0.3}, {0.02, 0.04}}) {
    const auto pts = sampleSphere(r, h);
    EXPECT_EQ(pts.size(), sphereCount(r, h));
    for (const Vec3& p : pts) EXPECT_NEAR(p.norm(), r, 1e-12);
    EXPECT_LT(maxNearestNeighbourGap(pts), 2 * h) << "r " << r << " h " << h;
    // Covers both poles' neighbourhoods.
    double zmin = INFINITY, zmax = -INFINITY;
    for (const Vec3& p : pts) zmin = std::min(zmin, p.z()), zmax = std::max(zmax, p.z());
    EXPECT_GT(zmax, r * (1 - 2.0 / pts.size()) - 1e-12);
    EXPECT_LT(zmin, -r * (1 - 2.0 / pts.size()) + 1e-12);
  }
  const auto tiny = sampleSphere(0.01, 0.05);
  ASSERT_EQ(tiny.size(), 1u);
  EXPECT_EQ(tiny[0], Vec3::Zero());
  EXPECT_EQ(sampleSphere(0.0, 0.05).size(), 1u);
}

TEST(PrimitiveSampling, CylinderCountsAndSurface) {
  for (const auto& [r, L, h] : std::vector<std::tuple<double, double, double>>{
           {0.05, 0.3, 0.02}, {0.1, 0.1, 0.1}, {0.02, 0.5, 0.05}, {0.3, 0.0, 0.07}, {0.25, 1.0, 0.01}}) {
    const auto pts = sampleCylinder(r, L, h);
    EXPECT_EQ(pts.size(), cylinderCount(r, L, h)) << r << " " << L << " " << h;
    for (const Vec3& p : pts) {
      const double rho = p.head<2>().norm();
      EXPECT_LE(std::abs(p.z()), L / 2 + 1e-12);
      const bool onSide = std::abs(rho - r) < 1e-12;
      const bool onCap = std::abs(std::abs(p.z()) - L / 2) < 1e-12 && rho <= r + 1e-12;
      EXPECT_TRUE(onSide || onCap) << p.transpose();
    }
  }
}

TEST(PrimitiveSampling, CapsuleCountsAndSurface) {
  for (const auto& [r, L, h] : std::vector<std::tuple<double, double, double>>{
           {0.05, 0.3, 0.02}, {0.1, 0.1, 0.1}, {0.02, 0.5, 0.05}, {0.3, 0.0, 0.07}}) {
    const auto pts = sampleCapsule(r, L, h);
    EXPECT_EQ(pts.size(), capsuleCount(r, L, h)) << r << " " << L << " " << h;
    size_t above = 0, below = 0;
    for (const Vec3& p : pts) {
      EXPECT_NEAR(distanceToSegmentZ(p, L / 2), r, 1e-12) << p.transpose();
      above += p.z() > L / 2;
      below += p.z() < -L / 2;
    }
    const size_t nh = static_cast<size_t>(std::max(6, cl(2 * kPi * r * r / (h * h))));
    EXPECT_EQ(above, nh);
    EXPECT_EQ(below, nh);
  }
}

TEST(PrimitiveSampling, Deterministic) {
  EXPECT_EQ(sampleSphere(0.1, 0.01), sampleSphere(0.1, 0.01));
  EXPECT_EQ(sampleBox(Vec3(0.1, 0.2, 0.3), 0.03), sampleBox(Vec3(0.1, 0.2, 0.3), 0.03));
  EXPECT_EQ(sampleCylinder(0.1, 0.2, 0.03), sampleCylinder(0.1, 0.2, 0.03));
  EXPECT_EQ(sampleCapsule(0.1, 0.2, 0.03), sampleCapsule(0.1, 0.2, 0.03));
}

TEST(PrimitiveSampling, RejectsBadArguments) {
  EXPECT_THROW(sampleBox(Vec3(1, 1, 1), 0.0), simplan::Error);
  EXPECT_THROW(sampleSphere(-1, 0.1), simplan::Error);
  EXPECT_THROW(sampleCylinder(0.1, NAN, 0.1), simplan::Error);
  EXPECT_THROW(sampleCapsule(0.1, 0.1, -0.1), simplan::Error);
}

TEST(PrimitiveSampling, BoundingSphere) {
  EXPECT_EQ(boundingSphere({}).radius, 0);
  const Sphere s = boundingSphere({Vec3(1, 0, 0), Vec3(3, 2, 0), Vec3(2, 1, 4)});
  EXPECT_EQ(s.center, Vec3(2, 1, 2));
  EXPECT_NEAR(s.radius, std::sqrt(1 + 1 + 4.0), 1e-15);
  const auto pts = sampleCapsule(0.1, 0.4, 0.02);
  const Sphere c = boundingSphere(pts);
  for (const Vec3& p : pts) EXPECT_LE((p - c.center).norm(), c.radius);
  EXPECT_NEAR(c.radius, 0.3, 1e-3);
}

// ---------------------------------------------------------------------------------------------------
// Real robot meshes, when the shared robot set is present.

TEST(RobotMeshes, UnitreeG1BinaryStlWithSolidHeader) {
  const fs::path dir = fs::path(robotsDir()) / "unitree_g1/robots/g1_description/meshes";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "robot meshes not found at " << dir;
  std::vector<fs::path> candidates;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().extension() == ".STL") candidates.push_back(entry.path());
  std::sort(candidates.begin(), candidates.end());
  for (const fs::path& p : candidates) {
    char head[5] = {};
    std::ifstream(p, std::ios::binary).read(head, 5);
    if (std::string(head, 5) != "solid") continue;
    const auto size = fs::file_size(p);
    const TriangleMesh m = readMesh(p.string());
    EXPECT_EQ(m.triangles.size(), (size - 84) / 50) << p;
    return;
  }
  GTEST_SKIP() << "no G1 STL with a \"solid\" header in " << dir;
}

TEST(RobotMeshes, AtlasObjHullContainsItsVertices) {
  const fs::path file = fs::path(robotsDir()) / "atlas/atlas/meshes/head_chull.obj";
  if (!fs::exists(file)) GTEST_SKIP() << "robot mesh not found at " << file;
  const TriangleMesh m = readMesh(file.string());
  ASSERT_FALSE(m.vertices.empty());
  const ConvexHull hull = convexHull(m.vertices);
  ASSERT_FALSE(hull.faces.empty());
  expectValidHull(hull, m.vertices);
}

// --- Farthest-point subsets (geometry.max_vertices) ---------------------------------------------

namespace {

// Largest distance from a dropped point to its nearest kept one, by brute force.
double coverageOf(const std::vector<Vec3>& pts, const std::vector<int>& kept) {
  std::vector<char> in(pts.size(), 0);
  for (int k : kept) in[k] = 1;
  double worst = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    if (in[i]) continue;
    double best = 1e300;
    for (int k : kept) best = std::min(best, (pts[i] - pts[k]).norm());
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace

TEST(FarthestPointSubset, KeepsAtMostTheBudgetAndEverythingUnderIt) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  std::vector<Vec3> pts;
  for (int i = 0; i < 300; ++i) pts.emplace_back(g(rng), 0.5 * g(rng), 0.2 * g(rng));
  for (int budget : {1, 2, 7, 64, 299, 300, 1000}) {
    const PointSubset s = farthestPointSubset(pts, budget);
    ASSERT_EQ(s.kept.size(), std::min<size_t>(budget, pts.size())) << budget;
    EXPECT_TRUE(std::is_sorted(s.kept.begin(), s.kept.end()));
    EXPECT_EQ(std::adjacent_find(s.kept.begin(), s.kept.end()), s.kept.end()) << "no index twice";
    EXPECT_NEAR(s.coverage, coverageOf(pts, s.kept), 1e-12) << budget;
    if (budget >= 300) {
      EXPECT_EQ(s.coverage, 0);
    }
  }
  EXPECT_NE(simplan::test::errorOf([&] { farthestPointSubset(pts, 0); }), "");
  // With room for them, the extreme points come first: a sampled box keeps its 8 corners.
  const std::vector<Vec3> box = sampleBox(Vec3(0.2, 0.1, 0.05), 0.02);
  for (int budget : {8, 26, 40}) {
    const PointSubset s = farthestPointSubset(box, budget);
    int corners = 0;
    for (int k : s.kept) corners += (box[k].cwiseAbs() - Vec3(0.1, 0.05, 0.025)).cwiseAbs().maxCoeff() < 1e-12;
    EXPECT_EQ(corners, 8) << budget;
  }
}

// On real mesh hulls (G1's collision meshes): every dropped hull vertex lies inside the kept
// vertices' hull within the coverage, the coverage shrinks as the budget grows, and it is within the
// factor 2 of the optimum that farthest-point sampling guarantees for the k-centre problem, checked
// against random subsets of the same size (no subset can beat the optimum).
TEST(FarthestPointSubset, KeepsRealMeshHullsWithinItsCoverage) {
  const fs::path dir = fs::path(robotsDir()) / "unitree_g1/robots/g1_description/meshes";
  if (!fs::is_directory(dir)) GTEST_SKIP() << "robot meshes not found at " << dir;
  int tested = 0;
  std::mt19937 rng(5);
  for (const char* name : {"pelvis_contour_link.STL", "left_knee_link.STL", "left_wrist_yaw_link.STL", "head_link.STL"}) {
    const fs::path file = dir / name;
    if (!fs::exists(file)) continue;
    const std::vector<Vec3> hullPts = convexHull(readMesh(file.string()).vertices).vertices;
    ASSERT_GT(hullPts.size(), 100u) << name;
    double previous = 1e300;
    for (int budget : {16, 64, 256}) {
      const PointSubset s = farthestPointSubset(hullPts, budget);
      std::vector<Vec3> kept;
      for (int k : s.kept) kept.push_back(hullPts[k]);
      const ConvexHull reduced = convexHull(kept);
      ASSERT_FALSE(reduced.planes.empty()) << name;
      double outside = 0;
      for (const Vec3& p : hullPts)
        for (const auto& pl : reduced.planes) outside = std::max(outside, pl.head<3>().dot(p) - pl[3]);
      EXPECT_LE(outside, s.coverage + 1e-12) << name << " at " << budget;
      EXPECT_LT(s.coverage, previous) << name << " at " << budget;
      previous = s.coverage;
      for (int trial = 0; trial < 5; ++trial) {
        std::vector<int> idx(hullPts.size());
        std::iota(idx.begin(), idx.end(), 0);
        std::shuffle(idx.begin(), idx.end(), rng);
        idx.resize(budget);
        EXPECT_LE(s.coverage, 2 * coverageOf(hullPts, idx) + 1e-12) << name << " at " << budget;
      }
    }
    ++tested;
  }
  if (tested == 0) GTEST_SKIP() << "none of the G1 meshes named here are in " << dir;
}
