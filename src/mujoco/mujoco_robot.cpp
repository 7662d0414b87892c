#include "simplan/mujoco_robot.hpp"

#include <mujoco/mujoco.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <set>
#include <utility>

#include "simplan/error.hpp"
#include "simplan/geometry.hpp"

namespace simplan {

namespace {

// ---------------------------------------------------------------------------------------------
// MJCF text

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x == 0 ? 0.0 : x);  // no "-0"
  return buf;
}

std::string num3(const Vec3& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

// MJCF quat order is w x y z.
std::string quatText(const Mat3& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}

std::string escapeXml(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// An inertia as MuJoCo wants it: principal moments and the rotation of the principal axes.
struct Principal {
  Vec3 moments = Vec3::Zero();
  Mat3 axes = Mat3::Identity();
};

Principal principalAxes(const Body& b) {
  Principal p;
  const Mat3 I = 0.5 * (b.inertia + b.inertia.transpose());
  if (I.cwiseAbs().maxCoeff() == 0) return p;
  // Already diagonal (as URDF inertias usually are): identity axes keep the body-frame rotation
  // exact, where sorted eigenvectors would be a permutation written with irrational quaternions.
  if (I(0, 1) == 0 && I(0, 2) == 0 && I(1, 2) == 0) {
    p.moments = I.diagonal();
  } else {
    Eigen::SelfAdjointEigenSolver<Mat3> es(I);
    if (es.info() != Eigen::Success) throw Error("", 0, b.name, "eigen solver failed on the body inertia");
    p.axes = es.eigenvectors();
    if (p.axes.determinant() < 0) p.axes.col(2) = -p.axes.col(2);  // a quaternion needs a rotation
    p.moments = es.eigenvalues();
  }
  // MuJoCo (balanceinertia="false") rejects moments that break A + B >= C; a thin rod or a flat
  // plate sits on that bound, where the eigen solver's rounding may cross it by an ulp or so.
  for (int k = 0; k < 3; ++k) {
    const double a = p.moments[(k + 1) % 3], c = p.moments[(k + 2) % 3];
    if (a + c < p.moments[k] && p.moments[k] - (a + c) <= 1e-12 * p.moments[k]) p.moments[k] = a + c;
  }
  return p;
}

double hullVolume(const geometry::ConvexHull& h) {
  double v = 0;
  for (const auto& f : h.faces) v += h.vertices[f[0]].dot(h.vertices[f[1]].cross(h.vertices[f[2]]));
  return std::abs(v) / 6.0;
}

// Below this a hull is treated as flat: MuJoCo 2.2.2 refuses meshes it finds of (almost) no volume.
constexpr double kMinMeshVolume = 1e-12;  // [m^3]

struct Names {
  std::vector<std::string> body;  // per simplan body, unique among MuJoCo bodies
  std::string free_joint;
};

// MuJoCo names its world body "world" and wants unique names per object type.
Names uniqueNames(const Model& model) {
  Names n;
  std::set<std::string> bodies{"world"};
  for (const Body& b : model.bodies) {
    std::string s = b.name;
    while (!bodies.insert(s).second) s += "_";
    n.body.push_back(s);
  }
  std::set<std::string> joints;
  for (const Joint& j : model.joints) joints.insert(j.name);
  n.free_joint = model.bodies.empty() ? "root" : model.bodies[0].name + "_free";
  while (joints.count(n.free_joint)) n.free_joint += "_";
  return n;
}

struct GeomSet {
  std::string assets;                // <mesh> elements
  std::vector<std::string> per_body; // <geom> elements per body
};

GeomSet contactGeoms(const Model& model, const MujocoOptions& opt) {
  GeomSet g;
  g.per_body.resize(model.nbody());
  int mesh_count = 0;
  for (int b = 0; b < model.nbody(); ++b) {
    const Body& body = model.bodies[b];
    // The groups this body's vertices belong to, in group order.
    std::set<int> groups;
    for (int i = body.vertex_begin; i < body.vertex_end; ++i) groups.insert(model.vertex_group[i]);
    for (int grp : groups) {
      geometry::ConvexHull own;
      const geometry::ConvexHull* hull = &body.hull;
      if (groups.size() > 1) {
        std::vector<Vec3> pts;
        for (int i = body.vertex_begin; i < body.vertex_end; ++i)
          if (model.vertex_group[i] == grp) pts.push_back(model.vertices[i]);
        own = geometry::convexHull(pts);
        hull = &own;
      }
      if (hull->vertices.empty()) continue;
      const double mu = model.contact_groups.at(grp).params.mu;
      // Robot geoms: contype 1, conaffinity 0 never pair with each other, only with the ground
      // (contype 0, conaffinity 1). Priority 1 over the ground's 0 makes MuJoCo take this geom's
      // friction instead of the larger of the two.
      const std::string common = " contype=\"1\" conaffinity=\"0\" condim=\"3\" priority=\"1\" friction=\"" +
                                 num(mu) + " 0.005 0.0001\"";
      if (!hull->faces.empty() && hull->vertices.size() >= 4 && hullVolume(*hull) >= kMinMeshVolume) {
        const std::string mesh = "simplan_hull_" + std::to_string(mesh_count++);
        std::string v;
        for (const Vec3& p : hull->vertices) {
          if (!v.empty()) v += ' ';
          v += num3(p);
        }
        g.assets += "    <mesh name=\"" + mesh + "\" vertex=\"" + v + "\"/>\n";
        g.per_body[b] += "<geom type=\"mesh\" mesh=\"" + mesh + "\"" + common + "/>";
      } else {
        for (const Vec3& p : hull->vertices)
          g.per_body[b] += "<geom type=\"sphere\" size=\"" + num(opt.point_radius) + "\" pos=\"" + num3(p) +
                           "\"" + common + "/>";
      }
    }
  }
  return g;
}

std::string buildMjcf(const Model& model, const MujocoOptions& opt) {
  if (!(opt.dt > 0)) throw Error("", 0, "dt", "MuJoCo timestep must be positive, got " + num(opt.dt));
  if (opt.njmax <= 0 || opt.nconmax <= 0) throw Error("", 0, "njmax/nconmax", "must be positive");
  if (!(opt.bound_mass >= 0) || !(opt.bound_inertia >= 0) || !(opt.point_radius > 0))
    throw Error("", 0, "", "MujocoOptions: bound_mass and bound_inertia must be >= 0, point_radius > 0");
  if (model.nbody() == 0) throw Error("", 0, "", "the model has no bodies");
  const Names names = uniqueNames(model);
  const GeomSet geoms = contactGeoms(model, opt);

  std::string x;
  x += "<mujoco model=\"" + escapeXml(model.name) + "\">\n";
  // Radians for the joint ranges; the inertias are ours (not from geoms) and must stay untouched.
  x += "  <compiler angle=\"radian\" inertiafromgeom=\"false\" balanceinertia=\"false\" boundmass=\"" +
       num(opt.bound_mass) + "\" boundinertia=\"" + num(opt.bound_inertia) +
       "\" settotalmass=\"-1\" fusestatic=\"false\"/>\n";
  x += "  <option timestep=\"" + num(opt.dt) + "\" gravity=\"" + num3(model.gravity) + "\" integrator=\"Euler\">\n";
  x += std::string("    <flag contact=\"") + (opt.contacts ? "enable" : "disable") + "\"/>\n";
  x += "  </option>\n";
  x += "  <size njmax=\"" + std::to_string(opt.njmax) + "\" nconmax=\"" + std::to_string(opt.nconmax) + "\"/>\n";
  if (!geoms.assets.empty()) x += "  <asset>\n" + geoms.assets + "  </asset>\n";
  x += "  <worldbody>\n";
  const double ground_mu = model.contact_groups.empty() ? ContactParams{}.mu : model.contact_groups[0].params.mu;
  const std::string world_contact = " contype=\"0\" conaffinity=\"1\" condim=\"3\" priority=\"0\" friction=\"" +
                                    num(ground_mu) + " 0.005 0.0001\"";
  if (opt.environment) {
    int k = 0;
    for (const Plane& pl : opt.environment->planes) {
      const double n = pl.normal.norm();
      if (!(n > 0)) throw Error("", 0, "environment.planes", "a plane normal must not be zero");
      const Vec3 normal = pl.normal / n;
      // A MuJoCo plane is solid below its local z = 0 and free above, as simplan's n.x <= offset.
      const Mat3 R = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), normal).toRotationMatrix();
      x += "    <geom name=\"simplan_plane_" + std::to_string(k++) + "\" type=\"plane\" size=\"0 0 1\" pos=\"" +
           num3(normal * (pl.offset / n)) + "\" quat=\"" + quatText(R) + "\"" + world_contact + "/>\n";
    }
    k = 0;
    for (const StaticBox& b : opt.environment->boxes)
      x += "    <geom name=\"simplan_box_" + std::to_string(k++) + "\" type=\"box\" size=\"" + num3(b.half_extents) +
           "\" pos=\"" + num3(b.pose.p) + "\" quat=\"" + quatText(b.pose.R) + "\"" + world_contact + "/>\n";
  } else if (opt.ground) {
    // size 0 0: an infinite plane (the size only matters for drawing it).
    x += "    <geom name=\"simplan_ground\" type=\"plane\" size=\"0 0 1\"" + world_contact + "/>\n";
  }

  // Bodies come in depth-first order with parents first, so a stack of open bodies suffices.
  std::vector<int> open;
  for (int b = 0; b < model.nbody(); ++b) {
    const Body& body = model.bodies[b];
    while (!open.empty() && open.back() != body.parent) {
      open.pop_back();
      x += std::string(2 * open.size() + 4, ' ') + "</body>\n";
    }
    if (body.parent >= 0 && open.empty()) throw Error("", 0, body.name, "bodies are not in depth-first order");
    const std::string ind(2 * open.size() + 4, ' ');
    // The root frame is the world origin for a fixed base; a free joint's qpos overrides it anyway.
    const Pose place = body.parent < 0 ? Pose() : body.tree;
    x += ind + "<body name=\"" + escapeXml(names.body[b]) + "\" pos=\"" + num3(place.p) + "\" quat=\"" +
         quatText(place.R) + "\">\n";
    if (body.parent < 0) {
      if (model.floating_base) x += ind + "  <joint name=\"" + escapeXml(names.free_joint) + "\" type=\"free\"/>\n";
    } else {
      const Joint& jt = model.joints.at(body.joint);
      const bool slide = jt.type == JointType::Prismatic;
      const bool limited = jt.type != JointType::Continuous && std::isfinite(jt.lower) && std::isfinite(jt.upper);
      x += ind + "  <joint name=\"" + escapeXml(jt.name) + "\" type=\"" + (slide ? "slide" : "hinge") +
           "\" pos=\"0 0 0\" axis=\"" + num3(body.axis) + "\" armature=\"" + num(jt.armature) + "\" damping=\"" +
           num(jt.damping) + "\" limited=\"" + (limited ? "true" : "false") + "\"";
      if (limited) x += " range=\"" + num(jt.lower) + " " + num(jt.upper) + "\"";
      x += "/>\n";
    }
    const Principal pr = principalAxes(body);
    x += ind + "  <inertial pos=\"" + num3(body.com) + "\" quat=\"" + quatText(pr.axes) + "\" mass=\"" +
         num(body.mass) + "\" diaginertia=\"" + num3(pr.moments) + "\"/>\n";
    if (!geoms.per_body[b].empty()) x += ind + "  " + geoms.per_body[b] + "\n";
    open.push_back(b);
  }
  while (!open.empty()) {
    open.pop_back();
    x += std::string(2 * open.size() + 4, ' ') + "</body>\n";
  }
  x += "  </worldbody>\n";

  if (opt.pd_actuators && model.nj() > 0) {
    x += "  <actuator>\n";
    for (const Joint& jt : model.joints) {
      const bool limited = std::isfinite(jt.effort_limit);
      x += "    <motor name=\"" + escapeXml(jt.name) + "\" joint=\"" + escapeXml(jt.name) + "\" gear=\"1\" ctrllimited=\"" +
           (limited ? "true" : "false") + "\"";
      if (limited) x += " ctrlrange=\"" + num(-jt.effort_limit) + " " + num(jt.effort_limit) + "\"";
      x += "/>\n";
    }
    x += "  </actuator>\n";
  }
  x += "</mujoco>\n";
  return x;
}

// ---------------------------------------------------------------------------------------------
// Loading

// mju_user_warning is one process-wide plain function pointer, so the handler can find its buffer
// only through a variable: a thread_local one, set only while this thread holds kLoadMutex during a
// load, keeps other threads' warnings out of it. The mutex keeps two loads from saving and
// restoring each other's handler out of order.
thread_local std::string* t_warning_sink = nullptr;

void collectWarning(const char* msg) {
  if (t_warning_sink) {
    t_warning_sink->append(msg).append("\n");
  } else {
    std::fprintf(stderr, "MuJoCo warning: %s\n", msg);
  }
}

class WarningCapture {
 public:
  explicit WarningCapture(std::string& sink) : lock_(mutex()), previous_(mju_user_warning) {
    t_warning_sink = &sink;
    mju_user_warning = collectWarning;
  }
  ~WarningCapture() {
    mju_user_warning = previous_;
    t_warning_sink = nullptr;
  }
  WarningCapture(const WarningCapture&) = delete;
  WarningCapture& operator=(const WarningCapture&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  void (*previous_)(const char*);
};

mjModel* loadFromString(const std::string& xml, const std::string& robot, std::string& warnings) {
  auto vfs = std::make_unique<mjVFS>();  // megabytes in 2.2.2: not on the stack
  mj_defaultVFS(vfs.get());
  const char* file = "simplan_model.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(xml.size())) != 0)
    throw Error("", 0, "", "MuJoCo: cannot make a virtual file for the model of '" + robot + "'");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), file)], xml.data(), xml.size());
  char err[2000] = "";
  mjModel* m = nullptr;
  {
    WarningCapture capture(warnings);
    m = mj_loadXML(file, vfs.get(), err, sizeof err);
  }
  mj_deleteVFS(vfs.get());
  if (!m) throw Error("", 0, "", "MuJoCo refused the model of '" + robot + "': " + (err[0] ? err : "no message"));
  // On success MuJoCo leaves its compiler's warning, if any, in the error buffer.
  if (err[0]) warnings.append(err).append("\n");
  return m;
}

Mat3 rotationFromQpos(const mjtNum* quat_wxyz) {
  return Eigen::Quaterniond(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3]).normalized().toRotationMatrix();
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string MujocoRobot::mjcf(const Model& model, const MujocoOptions& options) { return buildMjcf(model, options); }

MujocoRobot::MujocoRobot(const Model& model, const MujocoOptions& options)
    : nq_(model.nq), nv_(model.nv), floating_(model.floating_base), pd_(options.pd_actuators) {
  const std::string xml = buildMjcf(model, options);
  m_.reset(loadFromString(xml, model.name, load_warnings_));
  mjModel* m = m_.get();
  const Names names = uniqueNames(model);
  for (int b = 0; b < model.nbody(); ++b) {
    const int id = mj_name2id(m, mjOBJ_BODY, names.body[b].c_str());
    if (id < 0) throw Error("", 0, model.bodies[b].name, "MuJoCo has no such body");
    body_id_.push_back(id);
  }
  if (floating_) {
    const int id = mj_name2id(m, mjOBJ_JOINT, names.free_joint.c_str());
    if (id < 0 || m->jnt_type[id] != mjJNT_FREE) throw Error("", 0, names.free_joint, "MuJoCo made no free joint");
    free_q_ = m->jnt_qposadr[id];
    free_v_ = m->jnt_dofadr[id];
  }
  const int nj = model.nj();
  kp_.resize(nj);
  kd_.resize(nj);
  effort_.resize(nj);
  mimic_mult_.resize(nj);
  mimic_offset_.resize(nj);
  for (int j = 0; j < nj; ++j) {
    const Joint& jt = model.joints[j];
    const int id = mj_name2id(m, mjOBJ_JOINT, jt.name.c_str());
    const int want = jt.type == JointType::Prismatic ? mjJNT_SLIDE : mjJNT_HINGE;
    if (id < 0 || m->jnt_type[id] != want) throw Error("", 0, jt.name, "MuJoCo has no such joint of that type");
    qadr_.push_back(m->jnt_qposadr[id]);
    q_index_.push_back(jt.q_index);
    v_index_.push_back(jt.v_index);
    dadr_.push_back(m->jnt_dofadr[id]);
    if (pd_) {
      const int a = mj_name2id(m, mjOBJ_ACTUATOR, jt.name.c_str());
      // step() writes ctrl by simplan joint index.
      if (a != j) throw Error("", 0, jt.name, "MuJoCo's actuator order differs from the joint order");
    }
    kp_[j] = jt.kp;
    kd_[j] = jt.kd;
    effort_[j] = jt.effort_limit;
    mimic_of_.push_back(jt.mimic_of);
    mimic_mult_[j] = jt.mimic_multiplier;
    mimic_offset_[j] = jt.mimic_offset;
  }
  if (m->nq != nq_ || m->nv != nv_)
    throw Error("", 0, "", "MuJoCo has nq = " + std::to_string(m->nq) + ", nv = " + std::to_string(m->nv) +
                               "; simplan " + std::to_string(nq_) + ", " + std::to_string(nv_));
  target_ = VecX::Zero(nj);
  tau_ = VecX::Zero(nj);
  d_.reset(mj_makeData(m));
  if (!d_) throw Error("", 0, "", "MuJoCo could not allocate its data for '" + model.name + "'");
  setState(model.neutral(), VecX::Zero(nv_));
  forward();
}

void MujocoRobot::DeleteModel::operator()(mjModel* m) const { mj_deleteModel(m); }
void MujocoRobot::DeleteData::operator()(mjData* d) const { mj_deleteData(d); }

MujocoRobot::~MujocoRobot() = default;
MujocoRobot::MujocoRobot(MujocoRobot&&) noexcept = default;
MujocoRobot& MujocoRobot::operator=(MujocoRobot&&) noexcept = default;

void MujocoRobot::setState(const VecX& q, const VecX& v) {
  if (q.size() != nq_ || v.size() != nv_)
    throw Error("", 0, "", "MujocoRobot::setState: expected q of " + std::to_string(nq_) + " and v of " +
                               std::to_string(nv_) + ", got " + std::to_string(q.size()) + " and " +
                               std::to_string(v.size()));
  if (floating_) {
    mjtNum* qp = d_->qpos + free_q_;
    mjtNum* qv = d_->qvel + free_v_;
    for (int i = 0; i < 3; ++i) qp[i] = q[i];
    qp[3] = q[6];
    qp[4] = q[3];
    qp[5] = q[4];
    qp[6] = q[5];
    const Vec3 lin = rotationFromQpos(qp + 3) * v.head<3>();
    for (int i = 0; i < 3; ++i) {
      qv[i] = lin[i];
      qv[3 + i] = v[3 + i];
    }
  }
  const int nj = static_cast<int>(qadr_.size());
  for (int j = 0; j < nj; ++j) {
    d_->qpos[qadr_[j]] = q[q_index_[j]];
    d_->qvel[dadr_[j]] = v[v_index_[j]];
  }
  // A fresh state starts with no record of an earlier divergence (see checkMujocoWarnings).
  for (int w : {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC}) d_->warning[w].number = 0;
}

void MujocoRobot::forward() { mj_forward(m_.get(), d_.get()); }

void MujocoRobot::getState(VecX& q, VecX& v) const {
  q.resize(nq_);
  v.resize(nv_);
  if (floating_) {
    const mjtNum* qp = d_->qpos + free_q_;
    const mjtNum* qv = d_->qvel + free_v_;
    for (int i = 0; i < 3; ++i) q[i] = qp[i];
    q[3] = qp[4];
    q[4] = qp[5];
    q[5] = qp[6];
    q[6] = qp[3];
    const Vec3 lin = rotationFromQpos(qp + 3).transpose() * Vec3(qv[0], qv[1], qv[2]);
    for (int i = 0; i < 3; ++i) {
      v[i] = lin[i];
      v[3 + i] = qv[3 + i];
    }
  }
  const int nj = static_cast<int>(qadr_.size());
  for (int j = 0; j < nj; ++j) {
    q[q_index_[j]] = d_->qpos[qadr_[j]];
    v[v_index_[j]] = d_->qvel[dadr_[j]];
  }
}

void MujocoRobot::step(const VecX& q_desired_joints) {
  const int nj = static_cast<int>(qadr_.size());
  if (!pd_) throw Error("", 0, "", "MujocoRobot::step(q_desired): the model was built without PD actuators");
  if (q_desired_joints.size() != nj)
    throw Error("", 0, "", "MujocoRobot::step: expected " + std::to_string(nj) + " joint targets, got " +
                               std::to_string(q_desired_joints.size()));
  target_ = q_desired_joints;
  for (int j = 0; j < nj; ++j)
    if (mimic_of_[j] >= 0) target_[j] = mimic_mult_[j] * q_desired_joints[mimic_of_[j]] + mimic_offset_[j];
  for (int j = 0; j < nj; ++j) {
    const double t = kp_[j] * (target_[j] - d_->qpos[qadr_[j]]) - kd_[j] * d_->qvel[dadr_[j]];
    tau_[j] = std::clamp(t, -effort_[j], effort_[j]);
    d_->ctrl[j] = tau_[j];
  }
  mj_step(m_.get(), d_.get());
  checkMujocoWarnings();
}

void MujocoRobot::step() {
  mj_step(m_.get(), d_.get());
  checkMujocoWarnings();
}

// MuJoCo meets a NaN or a huge value in the state by resetting mjData to qpos0 and counting a
// warning; a benchmark or a replay would carry on from there without noticing.
void MujocoRobot::checkMujocoWarnings() const {
  for (int w : {mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_BADQACC})
    if (d_->warning[w].number > 0)
      throw Error("", 0, "", "MuJoCo found a bad number in " +
                                 std::string(w == mjWARN_BADQPOS ? "qpos" : w == mjWARN_BADQVEL ? "qvel" : "qacc") +
                                 " (dof " + std::to_string(d_->warning[w].lastinfo) +
                                 ") and reset the simulation; the motion diverged");
}

int MujocoRobot::ncon() const { return d_->ncon; }

double MujocoRobot::time() const { return d_->time; }

Pose MujocoRobot::bodyPose(int body) const {
  const int id = body_id_.at(body);
  const mjtNum* p = d_->xpos + 3 * id;
  const mjtNum* R = d_->xmat + 9 * id;  // row-major
  Mat3 M;
  M << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
  return Pose(M, Vec3(p[0], p[1], p[2]));
}

void MujocoRobot::contactWrench(int body, Vec3& force, Vec3& moment) const {
  const int id = body_id_.at(body);
  force.setZero();
  moment.setZero();
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    if (c.efc_address < 0) continue;  // excluded: no constraint, no force
    // MuJoCo's contact force acts on geom2's body and its opposite on geom1's (mj_rnePostConstraint).
    const double sign = m_->geom_bodyid[c.geom2] == id ? 1.0 : m_->geom_bodyid[c.geom1] == id ? -1.0 : 0.0;
    if (sign == 0) continue;
    mjtNum local[6];
    mj_contactForce(m_.get(), d_.get(), i, local);
    // The contact frame's rows are its axes (normal first) in world coordinates.
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) {
        f[k] += c.frame[3 * r + k] * local[r];
        t[k] += c.frame[3 * r + k] * local[3 + r];
      }
    const Vec3 pos(c.pos[0], c.pos[1], c.pos[2]);
    force += sign * f;
    moment += sign * (t + pos.cross(f));
  }
}

Vec6 MujocoRobot::frameWrench(const Frame& frame) const {
  Vec3 f, moment;
  contactWrench(frame.body, f, moment);
  const Pose X = bodyPose(frame.body) * frame.placement;
  Vec6 w;
  w.head<3>() = X.R.transpose() * f;
  w.tail<3>() = X.R.transpose() * (moment - X.p.cross(f));
  return w;
}

Pose MujocoRobot::rootPose() const {
  if (!floating_) return Pose();
  const mjtNum* qp = d_->qpos + free_q_;
  return Pose(rotationFromQpos(qp + 3), Vec3(qp[0], qp[1], qp[2]));
}

}  // namespace simplan
