#include "config/robustness.hpp"

#include <cmath>

#include "identify/parameter_names.hpp"
#include "model/overlay.hpp"

namespace simplan::config {

namespace {

constexpr const char* kSection = "robustness";

bool hasWildcard(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

// A name with a wildcard in its group or joint part stands for every match, each drawn on its own.
std::vector<std::string> expand(const YamlReader& r, const YAML::Node& at, const std::string& name, const Model& m,
                                const std::string& key) {
  if (!hasWildcard(name)) return {name};
  std::vector<std::string> out;
  const size_t dot = name.find('.');
  const std::string head = name.substr(0, dot);
  if (head == "contact") {
    const size_t dot2 = name.find('.', dot + 1);
    if (dot2 == std::string::npos) r.fail(at, key, "expected contact.<group>.<kp|kd|kp_h|kd_h|mu>");
    const std::string group = name.substr(dot + 1, dot2 - dot - 1), field = name.substr(dot2 + 1);
    for (const ContactGroup& g : m.contact_groups)
      if (globMatch(group, g.name)) out.push_back("contact." + g.name + "." + field);
  } else if (head == "joint_offset" && dot != std::string::npos) {
    const std::string pat = name.substr(dot + 1);
    for (const Joint& j : m.joints)
      if (j.mimic_of < 0 && globMatch(pat, j.name)) out.push_back("joint_offset." + j.name);
  } else {
    r.fail(at, key, "a wildcard may stand only for contact groups (contact.*.mu) or joints (joint_offset.*)");
  }
  if (out.empty()) r.fail(at, key, "'" + name + "' matches nothing in " + m.name);
  return out;
}

std::pair<double, double> readPair(const YamlReader& r, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 2) r.fail(n, key, "expected [lower, upper]");
  const double a = r.toDouble(n[0], key), b = r.toDouble(n[1], key);
  if (!(b >= a)) r.fail(n, key, "upper must not be below lower");
  return {a, b};
}

double probability(const YamlReader& r, const YAML::Node& n, const std::string& key) {
  const double p = r.toDouble(n, key);
  if (p < 0 || p > 1) r.fail(n, key, "must be in [0, 1]");
  return p;
}

// The range and distribution of one quantity: {range: [a, b]} (absolute) or {scale: [a, b]} (factors of
// the nominal value), distribution uniform (default), log_uniform or normal ({mean, sigma}, optionally
// truncated at the range; else at 3 sigma).
void readDistribution(const YamlReader& r, const YAML::Node& n, const std::string& key, Perturbation& p,
                      bool scale_allowed) {
  r.checkKeys(n, key, {"range", "scale", "distribution", "mean", "sigma"});
  if (n["range"] && n["scale"]) r.fail(n, key, "give range or scale, not both");
  std::string dist = "uniform";
  if (n["distribution"]) dist = r.toString(n["distribution"], key + ".distribution");
  if (dist == "uniform") p.distribution = Distribution::Uniform;
  else if (dist == "log_uniform") p.distribution = Distribution::LogUniform;
  else if (dist == "normal") p.distribution = Distribution::Normal;
  else r.fail(n["distribution"], key + ".distribution", "expected uniform, log_uniform or normal");
  if (n["scale"]) {
    if (!scale_allowed) r.fail(n["scale"], key + ".scale", "its nominal value is 0: give an absolute range");
    p.relative = true;
    std::tie(p.lower, p.upper) = readPair(r, n["scale"], key + ".scale");
  } else if (n["range"]) {
    std::tie(p.lower, p.upper) = readPair(r, n["range"], key + ".range");
  }
  if (p.distribution == Distribution::Normal) {
    if (!n["mean"] || !n["sigma"]) r.fail(n, key, "a normal distribution needs mean and sigma");
    p.mean = r.toDouble(n["mean"], key + ".mean");
    p.sigma = r.toDouble(n["sigma"], key + ".sigma");
    if (!(p.sigma > 0)) r.fail(n["sigma"], key + ".sigma", "must be positive");
    if (!n["range"] && !n["scale"]) p.lower = p.mean - 3 * p.sigma, p.upper = p.mean + 3 * p.sigma;
    // Rejection needs the range to hold a fair share of the distribution.
    if (p.upper < p.mean - 2 * p.sigma || p.lower > p.mean + 2 * p.sigma)
      r.fail(n, key, "the range lies more than 2 sigma from the mean");
  } else {
    if (n["mean"] || n["sigma"]) r.fail(n, key, "mean and sigma go with distribution: normal");
    if (!n["range"] && !n["scale"]) r.fail(n, key, "needs a range [lower, upper] or a scale [lower, upper]");
    if (p.distribution == Distribution::LogUniform && !(p.lower > 0))
      r.fail(n, key, "a log-uniform range must be positive");
  }
}

// identified.yaml's estimates as uniform ranges of +- sigmas standard deviations about the fitted value.
// When the robot is the fitted overlay (its `fitted:` map carries the value), the value is already
// in the model, so the range is centred on the model as it is: a scale 1 +- sigmas std / value, an
// offset 0 +- sigmas std, a contact value its own +- sigmas std. A quantity that the problem perturbs
// as well takes the fit's range: the fit knows this robot better than everyday model error does.
void readIdentified(const std::string& path, double sigmas, const Model& m, RobustnessSettings& out) {
  const YamlReader id(path);
  const YAML::Node& params = id.root()["parameters"];
  if (!params || !params.IsMap()) id.fail(id.root(), "parameters", "missing: not an identified.yaml of simplan identify");
  id.requireMap(params, "parameters");
  for (const auto& kv : params) {
    const std::string name = kv.first.as<std::string>(), key = "parameters." + name;
    if (name.rfind("bias.", 0) == 0) continue;  // sensors, not the model
    // A parameter the fit held at its initial value was not identified: the problem's own range (or
    // none) stays.
    if (kv.second["held"]) continue;
    if (!kv.second["value"] || !kv.second["std"]) id.fail(kv.second, key, "needs value and std");
    const double value = id.toDouble(kv.second["value"], key + ".value"), sd = id.toDouble(kv.second["std"], key + ".std");
    if (!(sd >= 0)) id.fail(kv.second["std"], key + ".std", "has no standard deviation (the fit could not compute it)");
    const ParameterDef def = parseParameterName(id, kv.first, name, m, out.params, key);
    Perturbation p;
    p.name = name;
    p.line = YamlReader::line(kv.first);
    const ParamKind k = def.kind;
    const bool scale = isScaleKind(k);
    bool in_model = false;
    for (const auto& [fname, fvalue] : m.fitted_parameters)
      in_model = in_model || (fname == name && std::abs(fvalue - value) <= 1e-9 * std::max(1.0, std::abs(value)));
    double centre = value, half = sigmas * sd;
    if (in_model) {
      centre = def.initial;  // the model's own: 1 for a scale, 0 for an offset
      if (scale) half = sigmas * sd / value;
    }
    p.lower = centre - half;
    p.upper = centre + half;
    // Nor beyond the fit's own bounds, which say what the robot cannot be: a value the data barely
    // determine (MuJoCo logs give contact kd a std of 1.4e4 about 104) would otherwise plan against
    // worlds the fit ruled out. In the model's terms when the value is already in it.
    const auto bound = [&](const char* which, double& side, bool below) {
      if (!kv.second[which]) return;
      double b = id.toDouble(kv.second[which], key + "." + which);
      if (in_model) b = scale ? b / value : isContactKind(k) ? b : b - value;
      side = below ? std::max(side, b) : std::min(side, b);
    };
    bound("lower", p.lower, true);
    bound("upper", p.upper, false);
    // A stiffness, friction or scale cannot reach 0: a range that would is cut at a tenth of the value.
    if (isPositiveKind(k) && p.lower <= 0.1 * centre) p.lower = 0.1 * centre;
    Perturbation* same = nullptr;
    for (Perturbation& q : out.perturbations)
      if (q.name == name) same = &q;
    if (same) {
      p.param = same->param;
      *same = p;
    } else {
      p.param = out.params.size();
      out.params.params.push_back(def);
      out.perturbations.push_back(p);
    }
  }
}

}  // namespace

void readRobustness(const YamlReader& r, const YAML::Node& n, const Model& m, RobustnessSettings& out) {
  const std::string s = kSection;
  r.checkKeys(n, s, {"scenarios", "aggregate", "cvar_fraction", "feasible_fraction", "racing", "racing_keep", "seed",
                     "link_groups", "joint_groups", "perturb", "drag_anchor_probability",
                     "carry_start_anchors_probability", "from_identification", "sigmas", "goal_margin",
                     "curriculum", "curriculum_ramp", "curriculum_hold", "held_out"});
  out.line = YamlReader::line(n);
  if (n["scenarios"]) {
    out.scenarios = r.toInt(n["scenarios"], s + ".scenarios");
    if (out.scenarios < 1 || out.scenarios > 1024) r.fail(n["scenarios"], s + ".scenarios", "must be 1 to 1024");
  }
  if (n["held_out"]) {
    out.held_out = r.toInt(n["held_out"], s + ".held_out");
    if (out.held_out < 0 || out.held_out > 1024) r.fail(n["held_out"], s + ".held_out", "must be 0 to 1024");
  }
  if (n["aggregate"]) {
    const std::string a = r.toString(n["aggregate"], s + ".aggregate");
    if (a == "mean") out.aggregate = Aggregate::Mean;
    else if (a == "cvar") out.aggregate = Aggregate::Cvar;
    else if (a == "worst") out.aggregate = Aggregate::Worst;
    else r.fail(n["aggregate"], s + ".aggregate", "expected mean, cvar or worst");
  }
  if (n["cvar_fraction"]) {
    out.cvar_fraction = r.toDouble(n["cvar_fraction"], s + ".cvar_fraction");
    if (!(out.cvar_fraction > 0 && out.cvar_fraction <= 1)) r.fail(n["cvar_fraction"], s + ".cvar_fraction", "must be in (0, 1]");
  }
  if (n["feasible_fraction"]) out.feasible_fraction = probability(r, n["feasible_fraction"], s + ".feasible_fraction");
  if (n["goal_margin"]) {
    out.goal_margin = r.toDouble(n["goal_margin"], s + ".goal_margin");
    if (!(out.goal_margin > 0 && out.goal_margin <= 1)) r.fail(n["goal_margin"], s + ".goal_margin", "must be in (0, 1]");
  }
  if (n["racing"]) out.racing = r.toBool(n["racing"], s + ".racing");
  if (n["curriculum"]) out.curriculum = r.toBool(n["curriculum"], s + ".curriculum");
  if (n["curriculum_ramp"]) out.curriculum_ramp = r.toBool(n["curriculum_ramp"], s + ".curriculum_ramp");
  if (n["curriculum_hold"]) {
    out.curriculum_hold = r.toInt(n["curriculum_hold"], s + ".curriculum_hold");
    if (out.curriculum_hold < 1) r.fail(n["curriculum_hold"], s + ".curriculum_hold", "must be at least 1");
  }
  if (n["racing_keep"]) {
    out.racing_keep = r.toDouble(n["racing_keep"], s + ".racing_keep");
    if (!(out.racing_keep > 0 && out.racing_keep <= 1)) r.fail(n["racing_keep"], s + ".racing_keep", "must be in (0, 1]");
  }
  if (n["seed"]) {
    const int seed = r.toInt(n["seed"], s + ".seed");
    if (seed < 1) r.fail(n["seed"], s + ".seed", "must be positive (leave it out to draw from the search seed)");
    out.seed = static_cast<unsigned long long>(seed);
  }
  if (n["drag_anchor_probability"])
    out.drag_anchor_probability = probability(r, n["drag_anchor_probability"], s + ".drag_anchor_probability");
  if (n["carry_start_anchors_probability"])
    out.carry_start_anchors_probability =
        probability(r, n["carry_start_anchors_probability"], s + ".carry_start_anchors_probability");
  readParameterGroups(r, n, m, out.params, s + ".");
  out.params.path = r.path();

  if (const auto pn = n["perturb"]) {
    r.requireMap(pn, s + ".perturb");
    for (const auto& kv : pn) {
      const std::string written = kv.first.as<std::string>(), key = s + ".perturb." + written;
      for (const std::string& name : expand(r, kv.first, written, m, key)) {
        for (const Perturbation& q : out.perturbations)
          if (q.name == name) r.fail(kv.first, key, "'" + name + "' is given twice");
        Perturbation p;
        p.name = name;
        p.line = YamlReader::line(kv.first);
        bool scale_allowed = true;
        if (name == "start.pitch") p.target = Perturbation::StartPitch, scale_allowed = false;
        else if (name == "control.latency_steps") p.target = Perturbation::LatencySteps, scale_allowed = false;
        else if (name == "contact.vertex_jitter") p.target = Perturbation::VertexJitter, scale_allowed = false;
        else {
          p.param = out.params.size();
          ParameterDef def = parseParameterName(r, kv.first, name, m, out.params, key);
          if (def.kind == ParamKind::SensorBias) r.fail(kv.first, key, "sensor biases do not change the motion");
          scale_allowed = def.initial != 0;
          out.params.params.push_back(def);
        }
        readDistribution(r, kv.second, key, p, scale_allowed);
        if (p.target == Perturbation::LatencySteps && !(p.lower >= 0 && p.upper <= 100))
          r.fail(kv.second, key, "a latency in steps must be within [0, 100]");
        if (p.target == Perturbation::VertexJitter && !(p.lower >= 0 && p.upper <= 0.05))
          r.fail(kv.second, key, "a vertex jitter must be within [0, 0.05] m");
        if (p.target == Perturbation::Parameter && !p.relative) {
          const ParameterDef& def = out.params.params[p.param];
          if (isPositiveKind(def.kind) && !(p.lower > 0)) r.fail(kv.second, key, "must stay positive");
        }
        out.perturbations.push_back(p);
      }
    }
  }
  if (n["sigmas"]) {
    out.sigmas = r.toDouble(n["sigmas"], s + ".sigmas");
    if (!(out.sigmas > 0)) r.fail(n["sigmas"], s + ".sigmas", "must be positive");
  }
  if (n["from_identification"]) {
    out.from_identification = r.toPath(n["from_identification"], s + ".from_identification");
    readIdentified(out.from_identification, out.sigmas, m, out);
  } else if (n["sigmas"]) {
    r.fail(n["sigmas"], s + ".sigmas", "goes with from_identification");
  }
}

}  // namespace simplan::config
