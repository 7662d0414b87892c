// URDF + overlay -> Model. urdfdom reads the robot; tinyxml2 reads the same file once more for what
// urdfdom drops: line numbers for error messages, file order of joints, capsule geometry (which
// urdfdom 3 rejects), and the raw counts that `simplan info` reports.
#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "model/overlay.hpp"
#include "simplan/error.hpp"
#include "simplan/geometry.hpp"
#include "simplan/robot_loader.hpp"

namespace fs = std::filesystem;

namespace simplan {

std::string bundledRobotsDir() {
  if (const char* env = std::getenv("SIMPLAN_ROBOTS_DIR")) return env;
  return std::string(SIMPLAN_SOURCE_DIR) + "/problems/robots";
}

void addPackagePath(LoadOptions& options, const std::string& s) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == s.size())
    throw Error("", 0, "--package-path", "expected NAME=DIR, got '" + s + "'");
  options.package_paths[s.substr(0, eq)] = s.substr(eq + 1);
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A joint's default stop: this many times its servo's stiffness (Joint::limit_kp).
constexpr double kStopStiffnessFactor = 10;

// urdfdom reports through console_bridge; keep its last error for our own one-line message.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) first_error = text;
  }
  std::string first_error;
};

struct Capsule {
  double radius, length;
};

// What tinyxml2 tells us about the file.
struct UrdfXml {
  std::map<std::string, int> link_line, joint_line;
  std::map<std::string, int> joint_order;  // joint name -> position in the file
  std::map<std::pair<std::string, int>, int> collision_line;       // (link, collision index)
  std::map<std::pair<std::string, int>, Capsule> capsules;         // (link, collision index)
  UrdfCounts counts;
  std::string patched;  // the XML handed to urdfdom (capsules as cylinders)
};

double attrDouble(const tinyxml2::XMLElement* e, const char* name, const std::string& file) {
  double v = 0;
  if (e->QueryDoubleAttribute(name, &v) != tinyxml2::XML_SUCCESS)
    throw Error(file, e->GetLineNum(), e->Name(), std::string("missing or bad attribute '") + name + "'");
  return v;
}

UrdfXml readXml(const std::string& file) {
  tinyxml2::XMLDocument doc;
  const auto rc = doc.LoadFile(file.c_str());
  if (rc == tinyxml2::XML_ERROR_FILE_NOT_FOUND || rc == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED)
    throw Error(file, 0, "", "cannot open file");
  if (rc != tinyxml2::XML_SUCCESS) {
    std::string msg = doc.ErrorStr() ? doc.ErrorStr() : "XML error";
    // tinyxml2's message repeats "Error=... ErrorID=... Line number=..."; keep the part after it.
    if (const auto p = msg.find(": "); p != std::string::npos) msg = msg.substr(p + 2);
    throw Error(file, doc.ErrorLineNum(), "", "malformed XML: " + msg);
  }
  tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw Error(file, 1, "", "not a URDF: no <robot> element");

  UrdfXml x;
  int order = 0;
  struct Edge {
    std::string joint, parent;
    int line;
  };
  std::map<std::string, Edge> parent_of;  // child link -> its joint
  for (auto* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    const char* name = e->Attribute("name");
    if (tag == "link") {
      if (!name) throw Error(file, e->GetLineNum(), "link", "a <link> has no name");
      x.link_line[name] = e->GetLineNum();
      ++x.counts.links;
      if (auto* in = e->FirstChildElement("inertial"))
        if (auto* m = in->FirstChildElement("mass")) x.counts.total_mass += attrDouble(m, "value", file);
      int ci = 0;
      for (auto* c = e->FirstChildElement("collision"); c; c = c->NextSiblingElement("collision"), ++ci) {
        ++x.counts.collision_geometries;
        x.collision_line[{name, ci}] = c->GetLineNum();
        auto* g = c->FirstChildElement("geometry");
        auto* shape = g ? g->FirstChildElement() : nullptr;
        if (shape && std::string(shape->Name()) == "capsule") {
          x.capsules[{name, ci}] = {attrDouble(shape, "radius", file), attrDouble(shape, "length", file)};
          shape->SetName("cylinder");  // urdfdom 3 knows no capsules; we sample the real shape later
        }
        if (shape) x.collision_line[{name, ci}] = shape->GetLineNum();
      }
    } else if (tag == "joint") {
      if (!name) throw Error(file, e->GetLineNum(), "joint", "a <joint> has no name");
      x.joint_line[name] = e->GetLineNum();
      x.joint_order[name] = order++;
      const char* type = e->Attribute("type");
      ++x.counts.joints_by_type[type ? type : "(none)"];
      if (e->FirstChildElement("mimic")) ++x.counts.mimic_joints;
      const auto* pe = e->FirstChildElement("parent");
      const auto* ce = e->FirstChildElement("child");
      const char* parent = pe ? pe->Attribute("link") : nullptr;
      const char* child = ce ? ce->Attribute("link") : nullptr;
      if (parent && child) {
        if (std::string(parent) == child)
          throw Error(file, e->GetLineNum(), name, std::string("the joint connects link '") + child + "' to itself");
        const auto [at, fresh] = parent_of.emplace(child, Edge{name, parent, e->GetLineNum()});
        if (!fresh)
          throw Error(file, e->GetLineNum(), name, std::string("link '") + child + "' is already the child of joint '" +
                                                       at->second.joint + "'; a link has one parent");
      }
    }
  }
  // urdfdom links a kinematic loop into a cycle of shared pointers before it finds no root, and then
  // leaks it (found by fuzzing); refuse loops here, with the joint that closes one.
  for (const auto& [link, edge] : parent_of) {
    std::set<std::string> seen{link};
    for (auto up = parent_of.find(edge.parent); up != parent_of.end(); up = parent_of.find(up->second.parent))
      if (!seen.insert(up->first).second)
        throw Error(file, edge.line, edge.joint, "the joints form a loop through link '" + up->first + "'");
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  x.patched = printer.CStr();
  return x;
}

Mat3 toMat3(const urdf::Rotation& r) {
  double qx, qy, qz, qw;
  r.getQuaternion(qx, qy, qz, qw);
  return Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
}

Pose toPose(const urdf::Pose& p) { return Pose(toMat3(p.rotation), Vec3(p.position.x, p.position.y, p.position.z)); }

bool isFinite(const Mat3& m) { return m.allFinite(); }

// Accumulates the inertia of merged links about the body origin.
struct InertiaSum {
  double mass = 0;
  Vec3 moment = Vec3::Zero();
  Mat3 I_origin = Mat3::Zero();

  void add(double m, const Vec3& c, const Mat3& Ic) {
    mass += m;
    moment += m * c;
    I_origin += Ic + m * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
  }
  void writeTo(Body& b) const {
    b.mass = mass;
    b.com = mass > 0 ? Vec3(moment / mass) : Vec3::Zero();
    b.inertia = I_origin - mass * (b.com.squaredNorm() * Mat3::Identity() - b.com * b.com.transpose());
    b.inertia = 0.5 * (b.inertia + b.inertia.transpose());
  }
};

// Splits order[begin, end) at the median of the longest axis until a part has at most
// kClusterSize vertices, so that the simulator can skip whole clusters far from any surface.
constexpr int kClusterSize = 16;
void clusterVertices(const std::vector<Vec3>& pts, std::vector<int>& order, int begin, int end, int offset,
                     std::vector<VertexCluster>& out) {
  if (end <= begin) return;
  Vec3 lo = pts[order[begin]], hi = lo;
  for (int i = begin; i < end; ++i) lo = lo.cwiseMin(pts[order[i]]), hi = hi.cwiseMax(pts[order[i]]);
  if (end - begin <= kClusterSize) {
    std::vector<Vec3> part;
    for (int i = begin; i < end; ++i) part.push_back(pts[order[i]]);
    const geometry::Sphere s = geometry::boundingSphere(part);
    out.push_back({offset + begin, offset + end, s.center, s.radius});
    return;
  }
  int axis;
  (hi - lo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  // Ties broken by index keep the split deterministic.
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, [&](int a, int b) {
    return pts[a][axis] < pts[b][axis] || (pts[a][axis] == pts[b][axis] && a < b);
  });
  clusterVertices(pts, order, begin, mid, offset, out);
  clusterVertices(pts, order, mid, end, offset, out);
}

class Loader {
 public:
  Loader(const std::string& urdf_path, const Overlay* overlay, const LoadOptions& options)
      : file_(urdf_path), overlay_(overlay), options_(options) {}

  Model load();

 private:
  std::string resolveUri(const std::string& uri, bool& ok) const;
  void addLink(const urdf::Link& link, int body, const Pose& placement, InertiaSum& inertia,
               std::vector<std::vector<Vec3>>& verts, std::vector<std::vector<int>>& vframe);
  void visit(const urdf::Link& link, int body, const Pose& placement, std::vector<InertiaSum>& inertias,
             std::vector<std::vector<Vec3>>& verts, std::vector<std::vector<int>>& vframe);
  double spacingFor(const std::string& link) const;
  std::optional<int> maxVerticesFor(const std::string& link) const;
  void applyOverlay();
  int line(const std::string& link) const {
    auto it = xml_.link_line.find(link);
    return it == xml_.link_line.end() ? 0 : it->second;
  }
  int jointLine(const std::string& joint) const {
    auto it = xml_.joint_line.find(joint);
    return it == xml_.joint_line.end() ? 0 : it->second;
  }

  std::string file_;
  const Overlay* overlay_;
  LoadOptions options_;
  UrdfXml xml_;
  urdf::ModelInterfaceSharedPtr urdf_;
  Model m_;
  std::vector<std::string> missing_visual_;
  std::vector<std::pair<std::string, std::string>> mimic_;  // joint, master
  std::vector<std::pair<double, double>> mimic_coeffs_;
};

std::string Loader::resolveUri(const std::string& uri, bool& ok) const {
  ok = true;
  const std::string pkg = "package://";
  if (uri.rfind(pkg, 0) == 0) {
    const std::string rest = uri.substr(pkg.size());
    const auto slash = rest.find('/');
    const std::string name = rest.substr(0, slash);
    const std::string tail = slash == std::string::npos ? "" : rest.substr(slash + 1);
    if (auto it = options_.package_paths.find(name); it != options_.package_paths.end())
      return (fs::path(it->second) / tail).string();
    if (overlay_) {
      if (auto it = overlay_->package_paths.find(name); it != overlay_->package_paths.end())
        return (fs::path(it->second) / tail).string();
    }
    if (const char* rpp = std::getenv("ROS_PACKAGE_PATH")) {
      std::stringstream ss(rpp);
      std::string dir;
      while (std::getline(ss, dir, ':'))
        if (!dir.empty() && fs::is_directory(fs::path(dir) / name)) return (fs::path(dir) / name / tail).string();
    }
    ok = false;
    return "";
  }
  std::string path = uri;
  if (path.rfind("file://", 0) == 0) path = path.substr(7);
  fs::path p(path);
  if (p.is_relative()) p = fs::path(file_).parent_path() / p;
  return p.lexically_normal().string();
}

double Loader::spacingFor(const std::string& link) const {
  double h = m_.vertex_spacing;
  if (overlay_)
    for (const auto& r : overlay_->link_spacing)
      if (globMatch(r.pattern, link)) h = r.value;
  return h;
}

std::optional<int> Loader::maxVerticesFor(const std::string& link) const {
  std::optional<int> budget = options_.max_vertices;
  if (!budget && overlay_) budget = overlay_->max_vertices;
  if (overlay_)
    for (const auto& r : overlay_->link_max_vertices)
      if (globMatch(r.pattern, link)) budget = static_cast<int>(r.value);
  return budget;
}

void Loader::addLink(const urdf::Link& link, int body, const Pose& placement, InertiaSum& inertia,
                     std::vector<std::vector<Vec3>>& verts, std::vector<std::vector<int>>& vframe) {
  const int frame = static_cast<int>(m_.frames.size());
  m_.frames.push_back({link.name, body, placement});

  if (link.inertial) {
    const auto& in = *link.inertial;
    if (!(in.mass >= 0) || !std::isfinite(in.mass))
      throw Error(file_, line(link.name), link.name, "inertial mass must be finite and non-negative");
    Mat3 Iin;
    Iin << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (!isFinite(Iin)) throw Error(file_, line(link.name), link.name, "inertia has a non-finite entry");
    const Pose io = placement * toPose(in.origin);
    const Mat3 Ic = io.R * Iin * io.R.transpose();
    const double emin = Eigen::SelfAdjointEigenSolver<Mat3>(Iin).eigenvalues().minCoeff();
    if (emin < -1e-9 * std::max(1.0, Iin.norm()))
      m_.warnings.push_back("link '" + link.name + "': inertia is not positive semi-definite");
    inertia.add(in.mass, io.p, Ic);
  }

  std::vector<Vec3> link_verts;  // body frame, every collision element of the link
  for (size_t ci = 0; ci < link.collision_array.size(); ++ci) {
    const auto& col = *link.collision_array[ci];
    if (!col.geometry) continue;
    const Pose cp = placement * toPose(col.origin);
    const double h = spacingFor(link.name);
    std::vector<Vec3> local;
    const auto key = std::make_pair(link.name, static_cast<int>(ci));
    const int col_line = xml_.collision_line.count(key) ? xml_.collision_line.at(key) : line(link.name);
    // A primitive's sampler knows nothing of the file; its refusal gets the collision's line here.
    auto sampled = [&](const auto& sample) {
      try {
        return sample();
      } catch (const Error& e) {
        throw Error(file_, col_line, link.name, e.what());
      }
    };
    if (auto cap = xml_.capsules.find(key); cap != xml_.capsules.end()) {
      local = sampled([&] { return geometry::sampleCapsule(cap->second.radius, cap->second.length, h); });
    } else {
      switch (col.geometry->type) {
        case urdf::Geometry::SPHERE:
          local = sampled([&] { return geometry::sampleSphere(static_cast<const urdf::Sphere&>(*col.geometry).radius, h); });
          break;
        case urdf::Geometry::BOX: {
          const auto& d = static_cast<const urdf::Box&>(*col.geometry).dim;
          local = sampled([&] { return geometry::sampleBox(Vec3(d.x, d.y, d.z), h); });
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& c = static_cast<const urdf::Cylinder&>(*col.geometry);
          local = sampled([&] { return geometry::sampleCylinder(c.radius, c.length, h); });
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& mesh = static_cast<const urdf::Mesh&>(*col.geometry);
          bool ok;
          const std::string path = resolveUri(mesh.filename, ok);
          if (!ok) {
            const std::string msg = "collision mesh '" + mesh.filename +
                                    "': unknown package (give --package-path NAME=DIR)";
            if (!options_.ignore_missing_meshes) throw Error(file_, col_line, link.name, msg);
            m_.warnings.push_back("link '" + link.name + "': " + msg + "; ignored");
            continue;
          }
          if (!fs::exists(path)) {
            const std::string msg = "collision mesh not found: " + path;
            if (!options_.ignore_missing_meshes) throw Error(file_, col_line, link.name, msg);
            m_.warnings.push_back("link '" + link.name + "': " + msg + "; ignored");
            continue;
          }
          const geometry::TriangleMesh tm = geometry::readMesh(path);
          const Vec3 s(mesh.scale.x, mesh.scale.y, mesh.scale.z);
          std::vector<Vec3> scaled;
          scaled.reserve(tm.vertices.size());
          for (const Vec3& v : tm.vertices) scaled.push_back(v.cwiseProduct(s));
          local = geometry::convexHull(scaled).vertices;
          break;
        }
        default:
          throw Error(file_, col_line, link.name, "unsupported collision geometry");
      }
    }
    for (const Vec3& v : local) link_verts.push_back(cp * v);
  }
  if (overlay_)
    for (const OverlayShape& sh : overlay_->added_shapes) {
      if (sh.link != link.name) continue;
      const double h = spacingFor(link.name);
      std::vector<Vec3> local;
      try {
        switch (sh.kind) {
          case OverlayShape::Kind::Sphere: local = geometry::sampleSphere(sh.size.x(), h); break;
          case OverlayShape::Kind::Box: local = geometry::sampleBox(sh.size, h); break;
          case OverlayShape::Kind::Cylinder: local = geometry::sampleCylinder(sh.size.x(), sh.size.y(), h); break;
        }
      } catch (const Error& e) {
        throw Error(overlay_->path, sh.line, "geometry.add", e.what());
      }
      const Pose cp = placement * sh.origin;
      for (const Vec3& v : local) link_verts.push_back(cp * v);
    }
  m_.frames[frame].geometry_vertices = static_cast<int>(link_verts.size());
  if (const auto budget = maxVerticesFor(link.name); budget && *budget < static_cast<int>(link_verts.size())) {
    const geometry::PointSubset subset = geometry::farthestPointSubset(link_verts, *budget);
    std::vector<Vec3> kept;
    for (int i : subset.kept) kept.push_back(link_verts[i]);
    link_verts = std::move(kept);
    m_.frames[frame].decimation_coverage = subset.coverage;
  }
  for (const Vec3& v : link_verts) {
    verts[body].push_back(v);
    vframe[body].push_back(frame);
  }

  for (const auto& vis : link.visual_array) {
    if (!vis || !vis->geometry || vis->geometry->type != urdf::Geometry::MESH) continue;
    bool ok;
    const std::string& uri = static_cast<const urdf::Mesh&>(*vis->geometry).filename;
    const std::string path = resolveUri(uri, ok);
    if (!ok || !fs::exists(path)) missing_visual_.push_back(ok ? path : uri);
  }
}

void Loader::visit(const urdf::Link& link, int body, const Pose& placement, std::vector<InertiaSum>& inertias,
                   std::vector<std::vector<Vec3>>& verts, std::vector<std::vector<int>>& vframe) {
  addLink(link, body, placement, inertias[body], verts, vframe);

  std::vector<urdf::JointSharedPtr> children = link.child_joints;
  std::sort(children.begin(), children.end(), [&](const auto& a, const auto& b) {
    return xml_.joint_order.at(a->name) < xml_.joint_order.at(b->name);
  });
  for (const auto& j : children) {
    const urdf::LinkConstSharedPtr child = urdf_->getLink(j->child_link_name);
    const Pose jp = placement * toPose(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::FIXED) {
      visit(*child, body, jp, inertias, verts, vframe);
      continue;
    }
    if (j->type == urdf::Joint::FLOATING || j->type == urdf::Joint::PLANAR || j->type == urdf::Joint::UNKNOWN)
      throw Error(file_, jointLine(j->name), j->name,
                  "joint type not supported inside the tree (only revolute, continuous, prismatic, fixed)");

    Joint jt;
    jt.name = j->name;
    jt.type = j->type == urdf::Joint::REVOLUTE     ? JointType::Revolute
              : j->type == urdf::Joint::CONTINUOUS ? JointType::Continuous
                                                   : JointType::Prismatic;
    Vec3 axis(j->axis.x, j->axis.y, j->axis.z);
    if (!(axis.norm() > 1e-12) || !axis.allFinite())
      throw Error(file_, jointLine(j->name), j->name, "joint axis is zero or not finite");
    if (jt.type == JointType::Continuous) {
      jt.lower = -kInf;
      jt.upper = kInf;
    } else if (j->limits) {
      jt.lower = j->limits->lower;
      jt.upper = j->limits->upper;
      if (jt.lower > jt.upper)
        throw Error(file_, jointLine(j->name), j->name, "joint limit lower > upper");
    } else {
      throw Error(file_, jointLine(j->name), j->name, "revolute or prismatic joint without <limit>");
    }
    jt.velocity_limit = (j->limits && j->limits->velocity > 0) ? j->limits->velocity : kInf;
    jt.effort_limit = (j->limits && j->limits->effort > 0) ? j->limits->effort : kInf;
    if (j->mimic) {
      mimic_.emplace_back(j->name, j->mimic->joint_name);
      mimic_coeffs_.emplace_back(j->mimic->multiplier, j->mimic->offset);
    }

    const int nb = static_cast<int>(m_.bodies.size());
    Body b;
    b.name = child->name;
    b.parent = body;
    b.joint = static_cast<int>(m_.joints.size());
    b.tree = jp;
    b.axis = axis.normalized();
    jt.body = nb;
    m_.bodies.push_back(b);
    m_.joints.push_back(jt);
    inertias.emplace_back();
    verts.emplace_back();
    vframe.emplace_back();
    visit(*child, nb, Pose(), inertias, verts, vframe);
  }
}

Model Loader::load() {
  xml_ = readXml(file_);

  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf_ = urdf::parseURDF(xml_.patched);
  console_bridge::restorePreviousOutputHandler();
  if (!urdf_) {
    std::string why = handler.first_error.empty() ? "urdfdom could not parse it" : handler.first_error;
    while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
    throw Error(file_, 0, "", "invalid URDF: " + why);
  }

  m_.name = urdf_->getName();
  m_.urdf_path = file_;
  m_.overlay_path = overlay_ ? overlay_->path : "";
  if (overlay_) m_.fitted_parameters = overlay_->fitted;
  m_.urdf = xml_.counts;
  m_.floating_base = true;
  if (overlay_ && overlay_->fixed_base) m_.floating_base = !*overlay_->fixed_base;
  if (options_.fixed_base) m_.floating_base = !*options_.fixed_base;
  if (overlay_ && overlay_->spacing) m_.vertex_spacing = *overlay_->spacing;
  if (options_.vertex_spacing) m_.vertex_spacing = *options_.vertex_spacing;

  const urdf::LinkConstSharedPtr root = urdf_->getRoot();
  if (!root) throw Error(file_, 0, "", "invalid URDF: no root link");
  Body rb;
  rb.name = root->name;
  m_.bodies.push_back(rb);
  std::vector<InertiaSum> inertias(1);
  std::vector<std::vector<Vec3>> verts(1);
  std::vector<std::vector<int>> vframe(1);
  visit(*root, 0, Pose(), inertias, verts, vframe);

  m_.nbase_q = m_.floating_base ? 7 : 0;
  m_.nbase_v = m_.floating_base ? 6 : 0;
  m_.nq = m_.nbase_q + m_.nj();
  m_.nv = m_.nbase_v + m_.nj();
  for (int j = 0; j < m_.nj(); ++j) {
    m_.joints[j].q_index = m_.nbase_q + j;
    m_.joints[j].v_index = m_.nbase_v + j;
  }
  for (int b = 0; b < m_.nbody(); ++b) inertias[b].writeTo(m_.bodies[b]);

  for (size_t i = 0; i < mimic_.size(); ++i) {
    Joint& jt = m_.joints[m_.jointIndex(mimic_[i].first)];
    jt.mimic_of = m_.jointIndex(mimic_[i].second);
    if (jt.mimic_of < 0)
      throw Error(file_, jointLine(jt.name), jt.name, "mimics joint '" + mimic_[i].second + "', which is not a moving joint");
    jt.mimic_multiplier = mimic_coeffs_[i].first;
    jt.mimic_offset = mimic_coeffs_[i].second;
  }
  if (!mimic_.empty())
    m_.warnings.push_back(std::to_string(mimic_.size()) +
                          " mimic joints kept as independent DoF; their position targets follow the mimicked joint");
  if (!missing_visual_.empty())
    m_.warnings.push_back(std::to_string(missing_visual_.size()) +
                          " visual meshes not found (visual only, ignored), first: " + missing_visual_.front());

  // Contact vertices, grouped by body.
  m_.contact_groups.push_back({"default", overlay_ ? overlay_->contact_default.applyTo({}) : ContactParams{}});
  if (overlay_ && overlay_->contact_law) m_.contact_law = *overlay_->contact_law;
  for (int b = 0; b < m_.nbody(); ++b) {
    Body& body = m_.bodies[b];
    body.vertex_begin = m_.nvertex();
    body.cluster_begin = static_cast<int>(m_.clusters.size());
    std::vector<int> order(verts[b].size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
    clusterVertices(verts[b], order, 0, static_cast<int>(order.size()), body.vertex_begin, m_.clusters);
    body.cluster_end = static_cast<int>(m_.clusters.size());
    for (int k : order) {
      m_.vertices.push_back(verts[b][k]);
      m_.vertex_body.push_back(b);
      m_.vertex_frame.push_back(vframe[b][k]);
      m_.vertex_group.push_back(0);
    }
    body.vertex_end = m_.nvertex();
    body.bound = geometry::boundingSphere(verts[b]);
    body.hull = geometry::convexHull(verts[b]);
  }

  applyOverlay();

  // A joint that moves no mass and has no armature has no defined acceleration.
  std::vector<double> subtree(m_.nbody(), 0.0);
  for (int b = m_.nbody() - 1; b >= 0; --b) {
    subtree[b] += m_.bodies[b].mass;
    if (b > 0) subtree[m_.bodies[b].parent] += subtree[b];
  }
  for (int b = 1; b < m_.nbody(); ++b) {
    const Joint& jt = m_.joints[m_.bodies[b].joint];
    if (subtree[b] <= 0 && jt.armature <= 0)
      throw Error(file_, jointLine(jt.name), jt.name,
                  "the joint moves no mass (link '" + m_.bodies[b].name +
                      "' and all links beyond it are massless); add an <inertial> or an armature in the overlay");
  }
  if (m_.floating_base && subtree[0] <= 0) throw Error(file_, 0, "", "a floating robot of zero total mass");
  m_.finalize();
  return std::move(m_);
}

void Loader::applyOverlay() {
  if (!overlay_) return;
  const Overlay& o = *overlay_;
  const std::string& of = o.path;

  // A stop that no rule gives follows the joint's final gains, so that a joint's own kp rule moves
  // its default stop too.
  std::vector<std::optional<double>> stop_kp(m_.joints.size()), stop_kd(m_.joints.size());
  for (const auto& rule : o.joint_rules) {
    int hits = 0;
    for (size_t j = 0; j < m_.joints.size(); ++j) {
      Joint& jt = m_.joints[j];
      if (rule.pattern != "default" && !globMatch(rule.pattern, jt.name)) continue;
      ++hits;
      if (rule.armature) jt.armature = *rule.armature;
      if (rule.damping) jt.damping = *rule.damping;
      if (rule.kp) jt.kp = *rule.kp;
      if (rule.kd) jt.kd = *rule.kd;
      if (rule.limit_kp) stop_kp[j] = rule.limit_kp;
      if (rule.limit_kd) stop_kd[j] = rule.limit_kd;
      if (rule.encoder_offset) jt.encoder_offset = *rule.encoder_offset;
    }
    if (hits == 0 && rule.pattern != "default")
      throw Error(of, rule.line, "joints." + rule.pattern, "matches no moving joint of " + m_.name);
  }
  for (size_t j = 0; j < m_.joints.size(); ++j) {
    Joint& jt = m_.joints[j];
    jt.limit_kp = stop_kp[j].value_or(kStopStiffnessFactor * jt.kp);
    jt.limit_kd = stop_kd[j].value_or(std::sqrt(kStopStiffnessFactor) * jt.kd);
  }

  // Inertial rules multiply and add, so their order does not matter; a merged link has no inertial
  // of its own any more, only the body that carries it.
  for (const auto& rule : o.inertial) {
    bool hit = false;
    for (Body& b : m_.bodies)
      if (globMatch(rule.pattern, b.name)) {
        hit = true;
        b.mass *= rule.mass_scale;
        b.inertia *= rule.mass_scale;
        b.com += rule.com_offset;
      }
    if (!hit) {
      for (const Frame& f : m_.frames)
        if (globMatch(rule.pattern, f.name))
          throw Error(of, rule.line, "inertial." + rule.pattern,
                      "link '" + f.name + "' is merged into body '" + m_.bodies[f.body].name + "': name that link");
      throw Error(of, rule.line, "inertial." + rule.pattern, "matches no link of " + m_.name);
    }
  }

  for (const auto& r : o.link_spacing) {
    bool hit = false;
    for (const Frame& f : m_.frames) hit = hit || globMatch(r.pattern, f.name);
    if (!hit) throw Error(of, r.line, "geometry.link_spacing." + r.pattern, "matches no link of " + m_.name);
  }

  for (const OverlayShape& sh : o.added_shapes)
    if (m_.frameIndex(sh.link) < 0) throw Error(of, sh.line, "geometry.add", "no link named '" + sh.link + "' in " + m_.name);

  for (const auto& r : o.link_max_vertices) {
    bool hit = false;
    for (const Frame& f : m_.frames) hit = hit || globMatch(r.pattern, f.name);
    if (!hit) throw Error(of, r.line, "geometry.link_max_vertices." + r.pattern, "matches no link of " + m_.name);
  }

  for (const auto& g : o.contact_groups) {
    const int gi = static_cast<int>(m_.contact_groups.size());
    m_.contact_groups.push_back({g.name, g.params.applyTo(m_.contact_groups[0].params)});
    std::vector<char> in_group(m_.frames.size(), 0);
    for (const auto& pat : g.link_patterns) {
      bool hit = false;
      for (size_t f = 0; f < m_.frames.size(); ++f)
        if (globMatch(pat, m_.frames[f].name)) hit = true, in_group[f] = 1;
      if (!hit) throw Error(of, g.line, "contact.groups." + g.name + ".links", "'" + pat + "' matches no link");
    }
    for (int v = 0; v < m_.nvertex(); ++v)
      if (in_group[m_.vertex_frame[v]]) m_.vertex_group[v] = gi;
  }

  if (!o.left_foot.empty()) {
    m_.left_foot = m_.frameIndex(o.left_foot);
    m_.right_foot = m_.frameIndex(o.right_foot);
    if (m_.left_foot < 0) throw Error(of, o.feet_line, "feet.left", "no link named '" + o.left_foot + "'");
    if (m_.right_foot < 0) throw Error(of, o.feet_line, "feet.right", "no link named '" + o.right_foot + "'");
  }

  for (const auto& pat : o.env_collision_links) {
    bool hit = false;
    for (int f = 0; f < static_cast<int>(m_.frames.size()); ++f)
      if (globMatch(pat, m_.frames[f].name)) {
        hit = true;
        if (std::find(m_.env_collision_frames.begin(), m_.env_collision_frames.end(), f) ==
            m_.env_collision_frames.end())
          m_.env_collision_frames.push_back(f);
      }
    if (!hit) throw Error(of, o.env_collision_line, "collision.environment_links", "'" + pat + "' matches no link");
  }
  for (size_t i = 0; i < o.self_ignore.size(); ++i) {
    const int a = m_.frameIndex(o.self_ignore[i].first), b = m_.frameIndex(o.self_ignore[i].second);
    if (a < 0 || b < 0)
      throw Error(of, o.self_ignore_lines[i], "collision.self_ignore",
                  "no link named '" + (a < 0 ? o.self_ignore[i].first : o.self_ignore[i].second) + "'");
    m_.self_collision_ignore.emplace_back(m_.frames[a].body, m_.frames[b].body);
  }

  for (const auto& p : o.postures) {
    VecX q = VecX::Zero(m_.nj());
    for (size_t i = 0; i < p.values.size(); ++i) {
      const auto& [name, value] = p.values[i];
      const std::string key = "postures." + p.name + "." + name;
      const int j = m_.jointIndex(name);
      if (j < 0) throw Error(of, p.lines[i], key, "no moving joint named '" + name + "'");
      const Joint& jt = m_.joints[j];
      if (value < jt.lower - 1e-9 || value > jt.upper + 1e-9) {
        std::ostringstream s;
        s << "value " << value << " is outside the joint's limits [" << jt.lower << ", " << jt.upper << "]";
        throw Error(of, p.lines[i], key, s.str());
      }
      q[j] = value;
    }
    m_.postures[p.name] = q;
  }

  if (!o.mirror.empty()) {
    // Joint axes and positions in the root frame at q = 0; the plane of symmetry is the root's x-z plane.
    std::vector<Pose> X(m_.nbody());
    for (int b = 1; b < m_.nbody(); ++b) X[b] = X[m_.bodies[b].parent] * m_.bodies[b].tree;
    auto axisOf = [&](int j) { return Vec3(X[m_.joints[j].body].R * m_.bodies[m_.joints[j].body].axis); };
    // A rotation axis is a pseudovector: reflected through y it becomes -diag(1,-1,1) a. A prismatic
    // axis is an ordinary vector: diag(1,-1,1) a.
    auto reflect = [&](int j) {
      Vec3 a = axisOf(j);
      a.y() = -a.y();
      return m_.joints[j].type == JointType::Prismatic ? a : Vec3(-a);
    };
    std::set<int> paired;
    for (const auto& pair : o.mirror) {
      const int l = m_.jointIndex(pair.left), r = m_.jointIndex(pair.right);
      if (l < 0) throw Error(of, pair.line, "mirror", "no moving joint named '" + pair.left + "'");
      if (r < 0) throw Error(of, pair.line, "mirror", "no moving joint named '" + pair.right + "'");
      if (paired.count(l) || paired.count(r))
        throw Error(of, pair.line, "mirror", "joint '" + pair.left + "' or '" + pair.right + "' is paired twice");
      double sign;
      if (pair.sign) {
        sign = *pair.sign;
      } else {
        const double d = reflect(l).dot(axisOf(r));
        if (std::abs(d) < 0.9)
          throw Error(of, pair.line, "mirror",
                      "axes of '" + pair.left + "' and '" + pair.right + "' are not mirror images; give the sign");
        sign = d > 0 ? 1 : -1;
      }
      paired.insert(l);
      paired.insert(r);
      m_.joints[l].mirror = r;
      m_.joints[r].mirror = l;
      m_.joints[l].mirror_sign = m_.joints[r].mirror_sign = sign;
    }
    for (int j = 0; j < m_.nj(); ++j) {
      if (paired.count(j)) continue;
      const Joint& jt = m_.joints[j];
      const double y = X[jt.body].p.y();
      const double d = reflect(j).dot(axisOf(j));
      if (std::abs(y) > 0.01 || std::abs(d) < 0.9)
        throw Error(of, 0, "mirror",
                    "joint '" + jt.name + "' is off the plane of symmetry but has no mirror partner");
      m_.joints[j].mirror = j;
      m_.joints[j].mirror_sign = d > 0 ? 1 : -1;
    }
  }
}

bool endsWith(std::string s, const std::string& suffix) {
  std::transform(s.begin(), s.end(), s.begin(), ::tolower);
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Model loadRobot(const std::string& spec, const LoadOptions& options) {
  std::string urdf_path, overlay_path;
  if (endsWith(spec, ".yaml") || endsWith(spec, ".yml")) {
    overlay_path = spec;
  } else if (endsWith(spec, ".urdf") || endsWith(spec, ".xml")) {
    urdf_path = spec;
    const fs::path beside = fs::path(spec).replace_extension(".yaml");
    if (!options.bare && fs::exists(beside)) overlay_path = beside.string();
  } else if (spec.find('/') == std::string::npos && !fs::exists(spec)) {
    const fs::path bundled = fs::path(bundledRobotsDir()) / spec / (spec + ".yaml");
    if (!fs::exists(bundled)) {
      std::string names;
      if (fs::is_directory(bundledRobotsDir()))
        for (const auto& e : fs::directory_iterator(bundledRobotsDir()))
          if (fs::exists(e.path() / (e.path().filename().string() + ".yaml")))
            names += (names.empty() ? "" : ", ") + e.path().filename().string();
      throw Error(spec, 0, "", "no such file, and no bundled robot of that name (bundled: " + names + ")");
    }
    overlay_path = bundled.string();
  } else {
    urdf_path = spec;
  }

  if (!overlay_path.empty()) {
    const Overlay overlay = readOverlay(overlay_path);
    if (urdf_path.empty()) urdf_path = overlay.urdf;
    return Loader(urdf_path, &overlay, options).load();
  }
  return Loader(urdf_path, nullptr, options).load();
}

}  // namespace simplan
