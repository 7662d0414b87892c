#include "oracle/urdf_for_mujoco.hpp"

#include <tinyxml2.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>

namespace simplan::oracle {

namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;

struct Xform {
  Mat3 R = Mat3::Identity();
  Vec3 p = Vec3::Zero();
  Xform operator*(const Xform& o) const { return {R * o.R, R * o.p + p}; }
};

[[noreturn]] void fail(const std::string& file, int line, const std::string& what) {
  throw std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what);
}

// Parses exactly n numbers (any whitespace) in double precision.
std::vector<double> parseNumbers(const char* text, size_t n, const std::string& file, int line,
                                 const std::string& what) {
  std::vector<double> v;
  const char* s = text;
  while (true) {
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') ++s;
    if (!*s) break;
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(s, &end);
    if (end == s || errno == ERANGE) fail(file, line, what + ": not a number in '" + text + "'");
    v.push_back(x);
    s = end;
  }
  if (v.size() != n) fail(file, line, what + ": expected " + std::to_string(n) + " numbers, got '" + text + "'");
  return v;
}

Vec3 vec3Attr(const tinyxml2::XMLElement* e, const char* name, const Vec3& dflt, const std::string& file) {
  const char* a = e ? e->Attribute(name) : nullptr;
  if (!a) return dflt;
  const auto v = parseNumbers(a, 3, file, e->GetLineNum(), std::string("<") + e->Name() + " " + name + ">");
  return Vec3(v[0], v[1], v[2]);
}

double doubleAttr(const tinyxml2::XMLElement* e, const char* name, double dflt, const std::string& file) {
  const char* a = e ? e->Attribute(name) : nullptr;
  if (!a) return dflt;
  return parseNumbers(a, 1, file, e->GetLineNum(), std::string("<") + e->Name() + " " + name + ">")[0];
}

Xform originOf(const tinyxml2::XMLElement* parent, const std::string& file) {
  const tinyxml2::XMLElement* o = parent->FirstChildElement("origin");
  Xform x;
  if (!o) return x;
  x.p = vec3Attr(o, "xyz", Vec3::Zero(), file);
  x.R = rpyToMatrix(vec3Attr(o, "rpy", Vec3::Zero(), file));
  return x;
}

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x == 0 ? 0.0 : x);  // no "-0"
  return buf;
}

std::string num3(const Vec3& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

struct LinkIn {
  std::string name;
  int line = 0;
  bool has_inertial = false;
  double mass = 0;
  Xform inertial;       // inertial frame in the link frame
  Mat3 I = Mat3::Zero();  // rotational inertia about the CoM, in the inertial frame
};

struct JointIn {
  std::string name, type, parent, child;
  int line = 0;
  Xform origin;
  Vec3 axis = Vec3::UnitX();
};

struct UrdfIn {
  std::string file, robot_name;
  std::vector<LinkIn> links;    // file order
  std::vector<JointIn> joints;  // file order
  std::map<std::string, int> link_index;
  std::map<std::string, int> parent_joint;                // child link -> joint
  std::map<std::string, std::vector<int>> child_joints;   // parent link -> joints, file order
  std::string root;
};

void loadDoc(tinyxml2::XMLDocument& doc, const std::string& file) {
  if (doc.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS)
    fail(file, doc.ErrorLineNum(), std::string("cannot read URDF: ") + (doc.ErrorStr() ? doc.ErrorStr() : "?"));
  if (!doc.FirstChildElement("robot")) fail(file, 0, "not a URDF: no <robot> element");
}

UrdfIn readUrdf(const std::string& file) {
  tinyxml2::XMLDocument doc;
  loadDoc(doc, file);
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  UrdfIn u;
  u.file = file;
  u.robot_name = robot->Attribute("name") ? robot->Attribute("name") : "robot";
  std::set<std::string> joint_names;
  for (const auto* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    const char* name = e->Attribute("name");
    if (tag == "link") {
      if (!name) fail(file, e->GetLineNum(), "<link> without a name");
      LinkIn l;
      l.name = name;
      l.line = e->GetLineNum();
      if (const auto* in = e->FirstChildElement("inertial")) {
        l.has_inertial = true;
        l.inertial = originOf(in, file);
        const auto* m = in->FirstChildElement("mass");
        if (!m || !m->Attribute("value")) fail(file, in->GetLineNum(), "<inertial> without <mass value>");
        l.mass = doubleAttr(m, "value", 0, file);
        if (!(l.mass >= 0) || !std::isfinite(l.mass)) fail(file, m->GetLineNum(), "bad mass");
        if (const auto* I = in->FirstChildElement("inertia")) {
          const double ixx = doubleAttr(I, "ixx", 0, file), iyy = doubleAttr(I, "iyy", 0, file),
                       izz = doubleAttr(I, "izz", 0, file), ixy = doubleAttr(I, "ixy", 0, file),
                       ixz = doubleAttr(I, "ixz", 0, file), iyz = doubleAttr(I, "iyz", 0, file);
          l.I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
        }
      }
      if (u.link_index.count(l.name)) fail(file, l.line, "link '" + l.name + "' defined twice");
      u.link_index[l.name] = static_cast<int>(u.links.size());
      u.links.push_back(l);
    } else if (tag == "joint") {
      if (!name) fail(file, e->GetLineNum(), "<joint> without a name");
      JointIn j;
      j.name = name;
      j.line = e->GetLineNum();
      if (!joint_names.insert(j.name).second) fail(file, j.line, "joint '" + j.name + "' defined twice");
      j.type = e->Attribute("type") ? e->Attribute("type") : "";
      const auto* p = e->FirstChildElement("parent");
      const auto* c = e->FirstChildElement("child");
      if (!p || !p->Attribute("link") || !c || !c->Attribute("link"))
        fail(file, j.line, "joint '" + j.name + "' lacks <parent link> or <child link>");
      j.parent = p->Attribute("link");
      j.child = c->Attribute("link");
      j.origin = originOf(e, file);
      if (const auto* a = e->FirstChildElement("axis")) j.axis = vec3Attr(a, "xyz", Vec3::UnitX(), file);
      u.joints.push_back(j);
    }
  }
  for (int ji = 0; ji < static_cast<int>(u.joints.size()); ++ji) {
    const JointIn& j = u.joints[ji];
    if (!u.link_index.count(j.parent)) fail(file, j.line, "joint '" + j.name + "': no link '" + j.parent + "'");
    if (!u.link_index.count(j.child)) fail(file, j.line, "joint '" + j.name + "': no link '" + j.child + "'");
    if (u.parent_joint.count(j.child)) fail(file, j.line, "link '" + j.child + "' has two parents");
    u.parent_joint[j.child] = ji;
    u.child_joints[j.parent].push_back(ji);
  }
  for (const LinkIn& l : u.links) {
    if (u.parent_joint.count(l.name)) continue;
    if (!u.root.empty()) fail(file, l.line, "several root links: '" + u.root + "' and '" + l.name + "'");
    u.root = l.name;
  }
  if (u.root.empty()) fail(file, 0, "no root link (the joints form a cycle)");
  if (u.link_index.count("world"))
    fail(file, u.links[u.link_index.at("world")].line,
         "the URDF has its own 'world' link; this oracle adds one itself and does not support that");
  return u;
}

// The inertia of every link merged into one body, in the body frame.
struct InertiaParts {
  struct Part {
    double m;
    Vec3 c;
    Mat3 Ic;  // about c, body axes
  };
  std::vector<Part> parts;

  double mass() const {
    double m = 0;
    for (const Part& p : parts) m += p.m;
    return m;
  }
  // Combined CoM and inertia about it; the parallel-axis terms are taken about the combined CoM
  // (not the body origin), which avoids the cancellation of large m*|c|^2 terms.
  void combine(double& m, Vec3& com, Mat3& Ic) const {
    m = mass();
    com.setZero();
    Ic.setZero();
    if (m <= 0) {
      for (const Part& p : parts) Ic += p.Ic;
      return;
    }
    for (const Part& p : parts) com += p.m * p.c;
    com /= m;
    for (const Part& p : parts) {
      const Vec3 d = p.c - com;
      Ic += p.Ic + p.m * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
    }
    Ic = 0.5 * (Ic + Ic.transpose());
  }
};

double rpyRoundTrip(const Mat3& R, Vec3& rpy) {
  rpy = matrixToRpy(R);
  return (rpyToMatrix(rpy) - R).cwiseAbs().maxCoeff();
}

void addOrigin(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* parent, const Xform& x, double& max_err,
               const std::string& file, const std::string& what) {
  Vec3 rpy;
  const double err = rpyRoundTrip(x.R, rpy);
  if (!(err < 1e-13))
    fail(file, 0, what + ": rotation does not survive the rpy round trip (error " + num(err) + ")");
  max_err = std::max(max_err, err);
  auto* o = doc.NewElement("origin");
  o->SetAttribute("xyz", num3(x.p).c_str());
  o->SetAttribute("rpy", num3(rpy).c_str());
  parent->InsertEndChild(o);
}

void addCompiler(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* robot, bool fusestatic) {
  // URDF import forces angle="radian" itself; inertiafromgeom="false" keeps the URDF inertias (no
  // geoms remain anyway); balanceinertia="false" so no inertia is altered; discardvisual in case.
  auto* mj = doc.NewElement("mujoco");
  auto* c = doc.NewElement("compiler");
  c->SetAttribute("angle", "radian");
  c->SetAttribute("discardvisual", "true");
  c->SetAttribute("fusestatic", fusestatic ? "true" : "false");
  c->SetAttribute("balanceinertia", "false");
  c->SetAttribute("inertiafromgeom", "false");
  c->SetAttribute("boundmass", "0");
  c->SetAttribute("boundinertia", "0");
  c->SetAttribute("strippath", "false");
  mj->InsertEndChild(c);
  robot->InsertFirstChild(mj);
}

void addFloating(tinyxml2::XMLDocument& doc, tinyxml2::XMLElement* robot, const std::string& root,
                 const std::set<std::string>& joint_names) {
  std::string name = root + "_floating_base";
  while (joint_names.count(name)) name += "_";
  auto* world = doc.NewElement("link");
  world->SetAttribute("name", "world");
  auto* j = doc.NewElement("joint");
  j->SetAttribute("name", name.c_str());
  j->SetAttribute("type", "floating");
  auto* p = doc.NewElement("parent");
  p->SetAttribute("link", "world");
  auto* c = doc.NewElement("child");
  c->SetAttribute("link", root.c_str());
  j->InsertEndChild(p);
  j->InsertEndChild(c);
  // After the <mujoco> block, before everything else.
  auto* first = robot->FirstChildElement("mujoco");
  if (first) {
    robot->InsertAfterChild(first, world);
  } else {
    robot->InsertFirstChild(world);
  }
  robot->InsertAfterChild(world, j);
}

std::string print(const tinyxml2::XMLDocument& doc) {
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

// mju_user_warning can hold only a plain function, hence one process-wide buffer.
std::string g_warnings;
void captureWarning(const char* msg) {
  g_warnings += msg;
  g_warnings += '\n';
}

}  // namespace

Mat3 rpyToMatrix(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 matrixToRpy(const Mat3& R) {
  // R = Rz(yaw) Ry(pitch) Rx(roll). pitch from atan2 stays accurate near +-pi/2, where yaw and roll
  // become ill-conditioned one by one; roll is then taken from what remains after removing yaw and
  // pitch, so the product reproduces R to rounding even near the singularity.
  const double cp = std::hypot(R(0, 0), R(1, 0));
  const double pitch = std::atan2(-R(2, 0), cp);
  const double yaw = cp > 1e-300 ? std::atan2(R(1, 0), R(0, 0)) : 0.0;
  const Mat3 rest = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()))
                        .toRotationMatrix()
                        .transpose() *
                    R;
  const double roll = std::atan2(rest(2, 1) - rest(1, 2), rest(1, 1) + rest(2, 2));
  return Vec3(roll, pitch, yaw);
}

MergedUrdf mergedUrdfForMujoco(const std::string& file, bool floating_base) {
  const UrdfIn u = readUrdf(file);
  MergedUrdf out;
  out.root = u.root;
  for (const LinkIn& l : u.links) out.total_mass += l.mass;

  // Walk the tree: each link gets the body (the nearest link at or above it reached by a moving
  // joint, or the root) and its pose in that body's frame.
  std::map<std::string, std::string> body_of;
  std::map<std::string, Xform> in_body;
  std::map<std::string, InertiaParts> inertia;  // body -> parts
  std::vector<std::pair<int, Xform>> moving;    // joint index, origin in the parent body's frame
  body_of[u.root] = u.root;
  in_body[u.root] = Xform();
  std::vector<std::string> order{u.root};
  // Depth first in file order of the joints (the order does not matter for the result).
  std::function<void(const std::string&)> visit = [&](const std::string& link) {
    const LinkIn& l = u.links[u.link_index.at(link)];
    const std::string& body = body_of.at(link);
    const Xform& X = in_body.at(link);
    if (l.has_inertial) {
      const Xform io = X * l.inertial;
      inertia[body].parts.push_back({l.mass, io.p, io.R * l.I * io.R.transpose()});
    }
    auto it = u.child_joints.find(link);
    if (it == u.child_joints.end()) return;
    for (int ji : it->second) {
      const JointIn& j = u.joints[ji];
      if (j.type == "fixed") {
        body_of[j.child] = body;
        in_body[j.child] = X * j.origin;
      } else if (j.type == "revolute" || j.type == "continuous" || j.type == "prismatic") {
        if (!(j.axis.norm() > 0) || !j.axis.allFinite())
          fail(file, j.line, "joint '" + j.name + "' has a zero or non-finite axis");
        body_of[j.child] = j.child;
        in_body[j.child] = Xform();
        moving.emplace_back(ji, X * j.origin);
        order.push_back(j.child);
      } else {
        fail(file, j.line, "joint '" + j.name + "' of type '" + j.type + "' is not supported inside the tree");
      }
      visit(j.child);
    }
  };
  visit(u.root);
  if (body_of.size() != u.links.size()) fail(file, 0, "some links are not connected to the root");

  // Output document.
  tinyxml2::XMLDocument doc;
  auto* robot = doc.NewElement("robot");
  robot->SetAttribute("name", u.robot_name.c_str());
  doc.InsertEndChild(robot);
  addCompiler(doc, robot, /*fusestatic=*/false);

  std::set<std::string> joint_names;
  for (const JointIn& j : u.joints) joint_names.insert(j.name);
  if (floating_base) addFloating(doc, robot, u.root, joint_names);

  // Links (bodies) in file order.
  std::set<std::string> bodies(order.begin(), order.end());
  for (const LinkIn& l : u.links) {
    if (!bodies.count(l.name)) continue;
    ++out.bodies;
    auto* le = doc.NewElement("link");
    le->SetAttribute("name", l.name.c_str());
    robot->InsertEndChild(le);
    double m;
    Vec3 com;
    Mat3 Ic;
    inertia[l.name].combine(m, com, Ic);
    if (l.name == u.root) out.root_mass = m;
    double emin = 0;
    if (!inertia[l.name].parts.empty()) {
      // Principal axes: I = V diag(lambda) V^T; V must be a proper rotation to be written as rpy.
      Eigen::SelfAdjointEigenSolver<Mat3> es(Ic);
      if (es.info() != Eigen::Success) fail(file, l.line, "eigen solver failed on the inertia of '" + l.name + "'");
      Mat3 V = es.eigenvectors();
      if (V.determinant() < 0) V.col(2) = -V.col(2);
      const Vec3 lambda = es.eigenvalues();
      emin = lambda.minCoeff();
      const double scale = std::max(Ic.norm(), 1e-300);
      if ((V * lambda.asDiagonal() * V.transpose() - Ic).norm() > 1e-14 * scale)
        fail(file, l.line, "inaccurate principal axes for '" + l.name + "'");
      auto* in = doc.NewElement("inertial");
      addOrigin(doc, in, Xform{V, com}, out.max_rpy_roundtrip_error, file, "inertial of '" + l.name + "'");
      auto* me = doc.NewElement("mass");
      me->SetAttribute("value", num(m).c_str());
      in->InsertEndChild(me);
      auto* ie = doc.NewElement("inertia");
      ie->SetAttribute("ixx", num(lambda[0]).c_str());
      ie->SetAttribute("iyy", num(lambda[1]).c_str());
      ie->SetAttribute("izz", num(lambda[2]).c_str());
      ie->SetAttribute("ixy", "0");
      ie->SetAttribute("ixz", "0");
      ie->SetAttribute("iyz", "0");
      in->InsertEndChild(ie);
      le->InsertEndChild(in);
    }
    const bool moves = floating_base || l.name != u.root;
    if (moves && (m < mjMINVAL || emin < mjMINVAL)) out.massless_bodies.push_back(l.name);
  }

  // The limits are copied from the original element.
  tinyxml2::XMLDocument src;
  loadDoc(src, file);
  std::map<std::string, const tinyxml2::XMLElement*> limits;
  for (const auto* e = src.FirstChildElement("robot")->FirstChildElement("joint"); e;
       e = e->NextSiblingElement("joint"))
    if (const auto* lim = e->FirstChildElement("limit")) limits[e->Attribute("name")] = lim;

  std::sort(moving.begin(), moving.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [ji, origin] : moving) {
    const JointIn& j = u.joints[ji];
    auto* je = doc.NewElement("joint");
    je->SetAttribute("name", j.name.c_str());
    je->SetAttribute("type", j.type.c_str());
    addOrigin(doc, je, origin, out.max_rpy_roundtrip_error, file, "joint '" + j.name + "'");
    auto* p = doc.NewElement("parent");
    p->SetAttribute("link", body_of.at(j.parent).c_str());
    je->InsertEndChild(p);
    auto* c = doc.NewElement("child");
    c->SetAttribute("link", j.child.c_str());
    je->InsertEndChild(c);
    auto* a = doc.NewElement("axis");
    a->SetAttribute("xyz", num3(j.axis).c_str());
    je->InsertEndChild(a);
    if (auto it = limits.find(j.name); it != limits.end() && j.type != "continuous") {
      auto* lim = doc.NewElement("limit");
      for (const char* attr : {"lower", "upper", "effort", "velocity"})
        if (it->second->Attribute(attr)) lim->SetAttribute(attr, num(doubleAttr(it->second, attr, 0, file)).c_str());
      je->InsertEndChild(lim);
    }
    // No <dynamics>: damping and friction stay 0 in MuJoCo, as aba() ignores them.
    robot->InsertEndChild(je);
  }
  out.xml = print(doc);
  return out;
}

std::string originalUrdfForMujoco(const std::string& file, bool floating_base) {
  tinyxml2::XMLDocument doc;
  loadDoc(doc, file);
  tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  std::set<std::string> joint_names;
  std::string root;
  {
    const UrdfIn u = readUrdf(file);  // validates the tree and finds the root
    root = u.root;
    for (const JointIn& j : u.joints) joint_names.insert(j.name);
  }
  for (auto* e = robot->FirstChildElement(); e;) {
    auto* next = e->NextSiblingElement();
    const std::string tag = e->Name();
    if (tag == "mujoco") {
      robot->DeleteChild(e);
    } else if (tag == "link") {
      for (auto* c = e->FirstChildElement(); c;) {
        auto* cn = c->NextSiblingElement();
        const std::string ct = c->Name();
        if (ct == "collision" || ct == "visual") e->DeleteChild(c);
        c = cn;
      }
    }
    e = next;
  }
  addCompiler(doc, robot, /*fusestatic=*/true);  // MuJoCo's own default for URDF
  if (floating_base) addFloating(doc, robot, root, joint_names);
  return print(doc);
}

MujocoWarningCapture::MujocoWarningCapture() : previous_(mju_user_warning) {
  g_warnings.clear();
  mju_user_warning = captureWarning;
}

MujocoWarningCapture::~MujocoWarningCapture() { mju_user_warning = previous_; }

const std::string& MujocoWarningCapture::text() const { return g_warnings; }

mjModel* loadMujocoFromString(const std::string& xml, std::string* error, std::string* warnings) {
  auto vfs = std::make_unique<mjVFS>();  // about 2 MB: not on the stack
  mj_defaultVFS(vfs.get());
  const char* name = "simplan_oracle_model.urdf";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    if (error) *error = "mj_makeEmptyFileVFS failed";
    return nullptr;
  }
  const int i = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char err[2000] = "";
  mjModel* m;
  {
    MujocoWarningCapture capture;
    m = mj_loadXML(name, vfs.get(), err, sizeof err);
    if (warnings) *warnings = capture.text();
  }
  mj_deleteVFS(vfs.get());
  if (!m && error) *error = err[0] ? err : "mj_loadXML failed without a message";
  return m;
}

}  // namespace simplan::oracle
