// Parameter sets of the identification: reading ident.yaml and true_params.yaml, applying a
// parameter vector to a Model, and writing the fitted overlay.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "config/yaml_reader.hpp"
#include "identify/parameter_names.hpp"
#include "model/overlay.hpp"
#include "simplan/error.hpp"
#include "simplan/identify.hpp"
#include "simplan/recording.hpp"

namespace simplan {

namespace fs = std::filesystem;
using config::YamlReader;

int ParameterSet::find(const std::string& name) const {
  for (int i = 0; i < size(); ++i)
    if (params[i].name == name) return i;
  return -1;
}

VecX ParameterSet::initial() const {
  VecX x(size());
  for (int i = 0; i < size(); ++i) x[i] = params[i].initial;
  return x;
}

namespace {

double& contactField(ContactParams& c, ParamKind k) {
  switch (k) {
    case ParamKind::ContactKp: return c.kp;
    case ParamKind::ContactKd: return c.kd;
    case ParamKind::ContactKpH: return c.kp_h;
    case ParamKind::ContactKdH: return c.kd_h;
    default: return c.mu;
  }
}

void splitDots(const std::string& s, std::vector<std::string>& out) {
  out.clear();
  std::string cur;
  for (char c : s) {
    if (c == '.') out.push_back(cur), cur.clear();
    else cur += c;
  }
  out.push_back(cur);
}

int indexOf(const std::vector<std::string>& v, const std::string& s) {
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i] == s) return static_cast<int>(i);
  return -1;
}

}  // namespace

// Groups: name -> list of patterns. Link groups hold bodies (a pattern must name the link that
// carries a body: a link merged into its parent has no inertia of its own any more).
void readParameterGroups(const YamlReader& r, const YAML::Node& root, const Model& m, ParameterSet& set,
                         const std::string& prefix) {
  if (const auto lg = root["link_groups"]) {
    r.requireMap(lg, prefix + "link_groups");
    for (const auto& kv : lg) {
      const std::string name = kv.first.as<std::string>(), key = prefix + "link_groups." + name;
      std::vector<int> bodies;
      for (const std::string& pat : r.toStringList(kv.second, key)) {
        bool hit = false;
        for (int b = 0; b < m.nbody(); ++b)
          if (globMatch(pat, m.bodies[b].name)) {
            hit = true;
            if (std::find(bodies.begin(), bodies.end(), b) == bodies.end()) bodies.push_back(b);
          }
        if (!hit) {
          for (const Frame& f : m.frames)
            if (globMatch(pat, f.name))
              r.fail(kv.second, key, "'" + pat + "' matches link '" + f.name + "', which is merged into body '" +
                                         m.bodies[f.body].name + "': name that link instead");
          r.fail(kv.second, key, "'" + pat + "' matches no link of " + m.name);
        }
      }
      set.link_group_names.push_back(name);
      set.link_group_bodies.push_back(bodies);
    }
  }
  if (const auto jg = root["joint_groups"]) {
    r.requireMap(jg, prefix + "joint_groups");
    for (const auto& kv : jg) {
      const std::string name = kv.first.as<std::string>(), key = prefix + "joint_groups." + name;
      std::vector<int> joints;
      for (const std::string& pat : r.toStringList(kv.second, key)) {
        bool hit = false;
        for (int j = 0; j < m.nj(); ++j)
          if (globMatch(pat, m.joints[j].name)) {
            hit = true;
            if (std::find(joints.begin(), joints.end(), j) == joints.end()) joints.push_back(j);
          }
        if (!hit) r.fail(kv.second, key, "'" + pat + "' matches no moving joint of " + m.name);
      }
      set.joint_group_names.push_back(name);
      set.joint_group_joints.push_back(joints);
    }
  }
}

// Resolves a parameter name (forms: docs/formats.md) against the model and the groups.
ParameterDef parseParameterName(const YamlReader& r, const YAML::Node& at, const std::string& name, const Model& m,
                                const ParameterSet& set, const std::string& key) {
  ParameterDef p;
  p.name = name;
  p.line = YamlReader::line(at);
  std::vector<std::string> part;
  splitDots(name, part);
  const std::string& head = part[0];
  auto linkGroup = [&](const std::string& g) {
    const int i = indexOf(set.link_group_names, g);
    if (i < 0) r.fail(at, key, "no link group '" + g + "' (define it under link_groups)");
    return i;
  };
  auto jointGroup = [&](const std::string& g) {
    const int i = indexOf(set.joint_group_names, g);
    if (i < 0) r.fail(at, key, "no joint group '" + g + "' (define it under joint_groups)");
    return i;
  };
  if (head == "contact" && part.size() == 3) {
    for (int g = 0; g < static_cast<int>(m.contact_groups.size()); ++g)
      if (m.contact_groups[g].name == part[1]) p.index = g;
    if (p.index < 0) r.fail(at, key, "the robot has no contact group '" + part[1] + "' (its overlay's contact.groups, or default)");
    const int k = indexOf({"kp", "kd", "kp_h", "kd_h", "mu"}, part[2]);
    if (k < 0) r.fail(at, key, "contact parameters are kp, kd, kp_h, kd_h, mu");
    p.kind = static_cast<ParamKind>(static_cast<int>(ParamKind::ContactKp) + k);
  } else if (head == "mass_scale" && part.size() == 2) {
    p.kind = ParamKind::MassScale;
    p.index = linkGroup(part[1]);
  } else if (head == "com_offset" && part.size() == 3) {
    p.kind = ParamKind::ComOffset;
    p.index = linkGroup(part[1]);
    p.axis = indexOf({"x", "y", "z"}, part[2]);
    if (p.axis < 0) r.fail(at, key, "the axis must be x, y or z");
  } else if ((head == "kp_scale" || head == "kd_scale") && part.size() == 2) {
    p.kind = head == "kp_scale" ? ParamKind::KpScale : ParamKind::KdScale;
    p.index = jointGroup(part[1]);
  } else if (head == "joint_offset" && part.size() == 2) {
    p.kind = ParamKind::JointOffset;
    p.index = m.jointIndex(part[1]);
    if (p.index < 0) r.fail(at, key, "no moving joint '" + part[1] + "' in " + m.name);
  } else if (head == "bias" && part.size() == 2) {
    p.kind = ParamKind::SensorBias;
    const std::vector<std::string> cols = Channels::names(m);
    p.index = indexOf(cols, part[1]);
    if (p.index < 0 || p.index < m.nj())
      r.fail(at, key, "biases are of imu_rx .. imu_wz, lfoot_fx .. lfoot_mz, rfoot_fx .. rfoot_mz (joint encoders: joint_offset.<joint>)");
  } else {
    r.fail(at, key,
           "unknown parameter (forms: contact.<group>.<kp|kd|kp_h|kd_h|mu>, mass_scale.<link group>, "
           "com_offset.<link group>.<x|y|z>, kp_scale.<joint group>, kd_scale.<joint group>, joint_offset.<joint>, "
           "bias.<column>)");
  }
  p.initial = currentValue(m, set, p);
  p.prior_mean = p.initial;
  return p;
}

namespace {

ParameterDef parseName(const YamlReader& r, const YAML::Node& at, const std::string& name, const Model& m,
                       const ParameterSet& set) {
  return parseParameterName(r, at, name, m, set, "parameters." + name);
}

void readGroups(const YamlReader& r, const YAML::Node& root, const Model& m, ParameterSet& set) {
  readParameterGroups(r, root, m, set, "");
}

void checkUnique(const YamlReader& r, const YAML::Node& at, const ParameterSet& set, const std::string& name) {
  if (set.find(name) >= 0) r.fail(at, "parameters." + name, "given twice");
}

}  // namespace

double currentValue(const Model& m, const ParameterSet&, const ParameterDef& p) {
  switch (p.kind) {
    case ParamKind::ContactKp:
    case ParamKind::ContactKd:
    case ParamKind::ContactKpH:
    case ParamKind::ContactKdH:
    case ParamKind::ContactMu: {
      ContactParams c = m.contact_groups[p.index].params;
      return contactField(c, p.kind);
    }
    case ParamKind::MassScale:
    case ParamKind::KpScale:
    case ParamKind::KdScale: return 1.0;
    default: return 0.0;
  }
}

Model applyParameters(const Model& model, const ParameterSet& set, const double* x) {
  Model m = model;
  bool inertia_changed = false;
  for (int i = 0; i < set.size(); ++i) {
    const ParameterDef& p = set.params[i];
    switch (p.kind) {
      case ParamKind::ContactKp:
      case ParamKind::ContactKd:
      case ParamKind::ContactKpH:
      case ParamKind::ContactKdH:
      case ParamKind::ContactMu: contactField(m.contact_groups[p.index].params, p.kind) = x[i]; break;
      case ParamKind::MassScale:
        for (int b : set.link_group_bodies[p.index]) {
          m.bodies[b].mass *= x[i];
          m.bodies[b].inertia *= x[i];
        }
        inertia_changed = true;
        break;
      case ParamKind::ComOffset:
        for (int b : set.link_group_bodies[p.index]) m.bodies[b].com[p.axis] += x[i];
        inertia_changed = true;
        break;
      case ParamKind::KpScale:
        for (int j : set.joint_group_joints[p.index]) m.joints[j].kp *= x[i];
        break;
      case ParamKind::KdScale:
        for (int j : set.joint_group_joints[p.index]) m.joints[j].kd *= x[i];
        break;
      case ParamKind::JointOffset:
      case ParamKind::SensorBias: break;
    }
  }
  // The dynamics read the joint-frame copies of mass properties, not com and inertia themselves.
  if (inertia_changed) m.finalize();
  return m;
}

Calibration calibrationOf(const Model& model, const ParameterSet& set, const double* x) {
  Calibration c;
  // A joint_offset parameter is the offset beyond the model's own calibration (Joint::encoder_offset),
  // as a mass scale is a factor on the model's own mass.
  c.joint_offset = model.encoderOffsets();
  c.bias = VecX::Zero(Channels::count(model));
  for (int i = 0; i < set.size(); ++i) {
    const ParameterDef& p = set.params[i];
    if (p.kind == ParamKind::JointOffset) c.joint_offset[p.index] += x[i];
    if (p.kind == ParamKind::SensorBias) c.bias[p.index] += x[i];
  }
  return c;
}

ParameterSet readTrueParameters(const std::string& path, const Model& m, VecX& values) {
  const YamlReader r(path);
  const YAML::Node& root = r.root();
  r.checkKeys(root, "", {"link_groups", "joint_groups", "parameters"});
  ParameterSet set;
  set.path = path;
  readGroups(r, root, m, set);
  if (!root["parameters"]) r.fail(root, "parameters", "missing: the hidden values, name: value");
  r.requireMap(root["parameters"], "parameters");
  std::vector<double> v;
  for (const auto& kv : root["parameters"]) {
    const std::string name = kv.first.as<std::string>();
    checkUnique(r, kv.first, set, name);
    ParameterDef p = parseName(r, kv.first, name, m, set);
    const double value = r.toDouble(kv.second, "parameters." + name);
    p.initial = p.prior_mean = value;
    set.params.push_back(p);
    v.push_back(value);
  }
  values = Eigen::Map<const VecX>(v.data(), static_cast<Eigen::Index>(v.size()));
  return set;
}

IdentifyConfig readIdentifyConfig(const std::string& path, const Model& m) {
  const YamlReader r(path);
  const YAML::Node& root = r.root();
  r.checkKeys(root, "", {"link_groups", "joint_groups", "parameters", "signals", "solver", "simulation"});
  IdentifyConfig cfg;
  ParameterSet& set = cfg.params;
  set.path = path;
  readGroups(r, root, m, set);
  if (!root["parameters"]) r.fail(root, "parameters", "missing: which parameters to fit");
  r.requireMap(root["parameters"], "parameters");
  for (const auto& kv : root["parameters"]) {
    const std::string name = kv.first.as<std::string>(), key = "parameters." + name;
    checkUnique(r, kv.first, set, name);
    ParameterDef p = parseName(r, kv.first, name, m, set);
    const YAML::Node& n = kv.second;
    r.checkKeys(n, key, {"lower", "upper", "initial", "prior"});
    if (!n["lower"] || !n["upper"]) r.fail(n, key, "needs lower and upper bounds");
    p.lower = r.toDouble(n["lower"], key + ".lower");
    p.upper = r.toDouble(n["upper"], key + ".upper");
    if (!(p.upper > p.lower)) r.fail(n, key, "upper must be larger than lower");
    if (n["initial"]) p.initial = r.toDouble(n["initial"], key + ".initial");
    p.prior_mean = p.initial;
    if (p.initial < p.lower || p.initial > p.upper) {
      std::ostringstream s;
      s << "the initial value " << p.initial << " is outside [lower, upper]";
      r.fail(n, key, s.str());
    }
    if (const auto pr = n["prior"]) {
      r.checkKeys(pr, key + ".prior", {"mean", "sigma"});
      if (pr["mean"]) p.prior_mean = r.toDouble(pr["mean"], key + ".prior.mean");
      if (!pr["sigma"]) r.fail(pr, key + ".prior", "needs sigma (the prior's standard deviation)");
      p.prior_sigma = r.toDouble(pr["sigma"], key + ".prior.sigma");
      if (!(p.prior_sigma > 0)) r.fail(pr["sigma"], key + ".prior.sigma", "must be positive");
    }
    set.params.push_back(p);
  }
  if (set.params.empty()) r.fail(root["parameters"], "parameters", "no parameter to fit");

  IdentifyOptions& o = cfg.options;
  if (const auto s = root["signals"]) {
    r.checkKeys(s, "signals", {"q", "imu_attitude", "imu_gyro", "foot_force", "foot_moment"});
    for (int k = 0; k < kSignalCount; ++k) {
      const std::string name = signalName(static_cast<Signal>(k)), key = "signals." + name;
      const auto n = s[name];
      if (!n) continue;
      r.checkKeys(n, key, {"weight", "sigma"});
      if (n["weight"] && n["sigma"]) r.fail(n, key, "give weight or sigma, not both");
      if (n["weight"]) {
        o.weights[k] = r.toDouble(n["weight"], key + ".weight");
        if (o.weights[k] < 0) r.fail(n["weight"], key + ".weight", "must not be negative");
      } else if (n["sigma"]) {
        const double sigma = r.toDouble(n["sigma"], key + ".sigma");
        if (!(sigma > 0)) r.fail(n["sigma"], key + ".sigma", "must be positive");
        o.weights[k] = 1.0 / sigma;
      }
    }
  }
  if (const auto s = root["solver"]) {
    r.checkKeys(s, "solver", {"max_iterations", "function_tolerance", "gradient_tolerance", "parameter_tolerance",
                              "fd_step", "loss", "loss_scale", "residual_every", "covariance", "threads",
                              "nonmonotonic_steps", "restarts", "determined_std"});
    if (s["max_iterations"]) o.max_iterations = r.toInt(s["max_iterations"], "solver.max_iterations");
    if (s["function_tolerance"]) o.function_tolerance = r.toDouble(s["function_tolerance"], "solver.function_tolerance");
    if (s["gradient_tolerance"]) o.gradient_tolerance = r.toDouble(s["gradient_tolerance"], "solver.gradient_tolerance");
    if (s["parameter_tolerance"]) o.parameter_tolerance = r.toDouble(s["parameter_tolerance"], "solver.parameter_tolerance");
    if (s["fd_step"]) o.fd_step = r.toDouble(s["fd_step"], "solver.fd_step");
    if (s["loss"]) o.loss = r.toString(s["loss"], "solver.loss");
    if (s["loss_scale"]) o.loss_scale = r.toDouble(s["loss_scale"], "solver.loss_scale");
    if (s["residual_every"]) o.residual_every = r.toInt(s["residual_every"], "solver.residual_every");
    if (s["covariance"]) o.covariance = r.toBool(s["covariance"], "solver.covariance");
    if (s["threads"]) o.threads = r.toInt(s["threads"], "solver.threads");
    if (s["nonmonotonic_steps"]) o.nonmonotonic_steps = r.toBool(s["nonmonotonic_steps"], "solver.nonmonotonic_steps");
    if (s["restarts"]) o.restarts = r.toInt(s["restarts"], "solver.restarts");
    if (s["determined_std"]) {
      o.determined_std = r.toDouble(s["determined_std"], "solver.determined_std");
      if (!(o.determined_std >= 0)) r.fail(s["determined_std"], "solver.determined_std", "must be >= 0 (0: fit every parameter)");
    }
  }
  o.sim.self_collision_every = 0;  // nothing measured depends on it
  if (const auto s = root["simulation"]) {
    r.checkKeys(s, "simulation", {"dt", "contact_smoothing", "anchor", "pd"});
    if (s["dt"]) o.sim.dt = r.toDouble(s["dt"], "simulation.dt");
    if (const auto c = s["contact_smoothing"]; c && c.IsSequence()) {
      // A schedule: fitted in turn, from smooth to sharp (IdentifyOptions::smoothing_schedule).
      if (c.size() == 0) r.fail(c, "simulation.contact_smoothing", "an empty list: give one length or several");
      for (const auto& v : c) {
        const double eps = r.toDouble(v, "simulation.contact_smoothing");
        if (!(eps >= 0)) r.fail(v, "simulation.contact_smoothing", "must not be negative");
        o.smoothing_schedule.push_back(eps);
      }
      o.sim.contact_smoothing = o.smoothing_schedule.front();
    } else if (c) {
      o.sim.contact_smoothing = r.toDouble(c, "simulation.contact_smoothing");
    }
    if (s["anchor"]) {
      const std::string a = r.toString(s["anchor"], "simulation.anchor");
      if (a == "reset") o.sim.anchor = AnchorMode::Reset;
      else if (a == "drag") o.sim.anchor = AnchorMode::Drag;
      else r.fail(s["anchor"], "simulation.anchor", "expected reset or drag");
    }
    if (const auto pd = s["pd"]) {
      // The servo law: the simulator's implicit PD, the explicit one, or both in turn
      // (IdentifyOptions::compare_pd_laws).
      const auto law = [&](const YAML::Node& v) {
        const std::string w = r.toString(v, "simulation.pd");
        if (w != "implicit" && w != "explicit") r.fail(v, "simulation.pd", "expected implicit or explicit, or a list of both");
        return w == "implicit";
      };
      if (pd.IsSequence()) {
        if (pd.size() != 2 || law(pd[0]) == law(pd[1])) r.fail(pd, "simulation.pd", "a list names implicit and explicit, once each");
        o.compare_pd_laws = true;
        o.sim.implicit_pd = law(pd[0]);
      } else {
        o.sim.implicit_pd = law(pd);
      }
    }
  }
  // The comparison of servo laws runs at the kept smoothing of a schedule: one length is a schedule too.
  if (o.compare_pd_laws && o.smoothing_schedule.empty()) o.smoothing_schedule = {o.sim.contact_smoothing};
  if (const std::string why = o.validate(); !why.empty()) r.fail(root, "", why);
  return cfg;
}

NoiseModel readNoise(const std::string& path) {
  const YamlReader r(path);
  const YAML::Node& root = r.root();
  r.checkKeys(root, "", {"seed", "q", "imu_attitude", "imu_gyro", "foot_force", "foot_moment"});
  NoiseModel n;
  auto nonNeg = [&](const YAML::Node& node, const std::string& key) {
    const double v = r.toDouble(node, key);
    if (v < 0) r.fail(node, key, "must not be negative");
    return v;
  };
  if (root["seed"]) {
    const double s = r.toDouble(root["seed"], "seed");
    if (s < 0 || s != std::floor(s)) r.fail(root["seed"], "seed", "expected a non-negative integer");
    n.seed = static_cast<unsigned long long>(s);
  }
  if (root["q"]) n.q = nonNeg(root["q"], "q");
  if (root["imu_attitude"]) n.imu_attitude = nonNeg(root["imu_attitude"], "imu_attitude");
  if (root["imu_gyro"]) n.imu_gyro = nonNeg(root["imu_gyro"], "imu_gyro");
  for (const char* k : {"foot_force", "foot_moment"}) {
    const auto node = root[k];
    if (!node) continue;
    r.checkKeys(node, k, {"absolute", "relative"});
    double& a = std::string(k) == "foot_force" ? n.force_absolute : n.moment_absolute;
    double& rel = std::string(k) == "foot_force" ? n.force_relative : n.moment_relative;
    if (node["absolute"]) a = nonNeg(node["absolute"], std::string(k) + ".absolute");
    if (node["relative"]) rel = nonNeg(node["relative"], std::string(k) + ".relative");
  }
  return n;
}

void writeFittedOverlay(const std::string& path, const Model& model, const ParameterSet& set, const VecX& x,
                        bool fitted_map) {
  const Model fitted = applyParameters(model, set, x.data());
  YAML::Node root;
  fs::path src_dir;
  if (!model.overlay_path.empty()) {
    root = YAML::LoadFile(model.overlay_path);
    src_dir = fs::absolute(fs::path(model.overlay_path)).parent_path();
  }
  // The new overlay may live anywhere: paths become absolute.
  root["urdf"] = fs::absolute(fs::path(model.urdf_path)).lexically_normal().string();
  if (root["package_paths"])
    for (auto kv : root["package_paths"]) {
      fs::path p(kv.second.as<std::string>());
      if (p.is_relative()) p = src_dir / p;
      kv.second = p.lexically_normal().string();
    }

  // Every contact group with all five values, so that none inherits a changed default.
  auto contactNode = [&](const ContactParams& c, YAML::Node n) {
    n["kp"] = c.kp;
    n["kd"] = c.kd;
    n["kp_h"] = c.kp_h;
    n["kd_h"] = c.kd_h;
    n["mu"] = c.mu;
  };
  bool contact_fitted = false;
  for (const auto& p : set.params) contact_fitted = contact_fitted || isContactKind(p.kind);
  if (contact_fitted) {
    contactNode(fitted.contact_groups[0].params, root["contact"]["default"]);
    for (size_t g = 1; g < fitted.contact_groups.size(); ++g)
      contactNode(fitted.contact_groups[g].params, root["contact"]["groups"][fitted.contact_groups[g].name]);
  }

  // Gains and encoder offsets: one rule per changed joint, appended so that it is applied after
  // every pattern.
  const VecX offset_before = model.encoderOffsets();
  const VecX offset_after = calibrationOf(model, set, x.data()).joint_offset;
  for (int j = 0; j < model.nj(); ++j) {
    const Joint& a = model.joints[j];
    const Joint& b = fitted.joints[j];
    const bool offset_changed = offset_after[j] != offset_before[j];
    if (a.kp == b.kp && a.kd == b.kd && !offset_changed) continue;
    YAML::Node joints = root["joints"];
    YAML::Node rule;
    if (joints[a.name]) rule = YAML::Clone(joints[a.name]);
    joints.remove(a.name);
    rule["kp"] = b.kp;
    rule["kd"] = b.kd;
    if (offset_changed) rule["encoder_offset"] = offset_after[j];
    joints[a.name] = rule;
  }

  // Inertial rules are cumulative (docs/robot-overlay.md), so a fitted change is one more rule.
  std::vector<double> scale(model.nbody(), 1.0);
  std::vector<Vec3> offset(model.nbody(), Vec3::Zero());
  std::vector<char> touched(model.nbody(), 0);
  for (int i = 0; i < set.size(); ++i) {
    const ParameterDef& p = set.params[i];
    if (p.kind == ParamKind::MassScale)
      for (int b : set.link_group_bodies[p.index]) scale[b] *= x[i], touched[b] = 1;
    if (p.kind == ParamKind::ComOffset)
      for (int b : set.link_group_bodies[p.index]) offset[b][p.axis] += x[i], touched[b] = 1;
  }
  for (int b = 0; b < model.nbody(); ++b) {
    if (!touched[b]) continue;
    YAML::Node inertial = root["inertial"];
    const std::string& name = model.bodies[b].name;
    double s = scale[b];
    Vec3 o = offset[b];
    if (inertial[name]) {
      if (inertial[name]["mass_scale"]) s *= inertial[name]["mass_scale"].as<double>();
      if (inertial[name]["com_offset"])
        for (int k = 0; k < 3; ++k) o[k] += inertial[name]["com_offset"][k].as<double>();
      inertial.remove(name);
    }
    YAML::Node rule;
    rule["mass_scale"] = s;
    YAML::Node off(YAML::NodeType::Sequence);
    for (int k = 0; k < 3; ++k) off.push_back(o[k]);
    off.SetStyle(YAML::EmitterStyle::Flow);
    rule["com_offset"] = off;
    rule.SetStyle(YAML::EmitterStyle::Flow);
    inertial[name] = rule;
  }

  const YAML::Node before = YAML::Clone(root["fitted"]);
  root.remove("fitted");
  if (fitted_map) {
    // Values of this fit and of any earlier one the source overlay carried.
    YAML::Node f;
    if (before && before.IsMap())
      for (const auto& kv : before) f[kv.first.as<std::string>()] = kv.second;
    for (int i = 0; i < set.size(); ++i)
      if (set.params[i].kind != ParamKind::SensorBias) f[set.params[i].name] = x[i];
    root["fitted"] = f;
  }

  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << root;
  writeFileAtomically(path, std::string(fitted_map ? "# Robot overlay fitted by simplan identify" : "# Robot overlay with parameter values applied by simplan apply-params") + " (docs/robot-overlay.md); source: " +
                                (model.overlay_path.empty() ? model.urdf_path : model.overlay_path) + "\n" +
                                out.c_str() + "\n");
}

}  // namespace simplan
