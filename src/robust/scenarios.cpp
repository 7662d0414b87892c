// Drawing the perturbed worlds of robust planning, building their models and combining their scores.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "simplan/robustness.hpp"

namespace simplan {

const char* toString(Aggregate a) {
  switch (a) {
    case Aggregate::Mean: return "mean";
    case Aggregate::Cvar: return "cvar";
    default: return "worst";
  }
}

namespace {

// SplitMix64: one independent stream per (seed, scenario, quantity), so that a draw depends on
// nothing but those three numbers.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class Stream {
 public:
  Stream(std::uint64_t seed, std::uint64_t scenario, std::uint64_t quantity)
      : state_(mix(mix(mix(seed) ^ scenario) ^ (quantity + 0x5851F42D4C957F2Dull))) {}
  double uniform() { return double((state_ = mix(state_)) >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  std::uint64_t bits() { return state_ = mix(state_); }

 private:
  std::uint64_t state_;
};

// Quantity streams beyond the perturbation list.
constexpr std::uint64_t kAnchorStream = 1000001, kCarryStream = 1000002, kJitterSeedStream = 1000003;

double draw(const Perturbation& p, Stream& s) {
  switch (p.distribution) {
    case Distribution::Uniform: return p.lower + s.uniform() * (p.upper - p.lower);
    case Distribution::LogUniform: return p.lower * std::exp(s.uniform() * std::log(p.upper / p.lower));
    case Distribution::Normal:
      // Truncated by rejection; the bounds hold at least a few percent of the mass (checked on reading),
      // and after many misses the value is clamped so that a draw always ends.
      for (int tries = 0; tries < 1000; ++tries) {
        const double v = p.mean + p.sigma * s.normal();
        if (v >= p.lower && v <= p.upper) return v;
      }
      return std::clamp(p.mean, p.lower, p.upper);
  }
  return p.lower;
}

}  // namespace

std::vector<Scenario> drawScenarios(const RobustnessSettings& st, AnchorMode nominal_anchor,
                                    int count, unsigned long long seed, bool nominal_first) {
  std::vector<Scenario> out;
  const VecX nominal = st.params.initial();
  for (int k = 0; k < count; ++k) {
    Scenario s;
    s.index = k;
    s.params = nominal;
    s.anchor = nominal_anchor;
    if (nominal_first && k == 0) {
      for (const Perturbation& p : st.perturbations)
        s.values.emplace_back(p.name, p.target == Perturbation::Parameter ? nominal[p.param] : 0.0);
      out.push_back(std::move(s));
      continue;
    }
    const std::uint64_t id = static_cast<std::uint64_t>(k);
    for (size_t q = 0; q < st.perturbations.size(); ++q) {
      const Perturbation& p = st.perturbations[q];
      Stream rng(seed, id, q);
      double v = draw(p, rng);
      switch (p.target) {
        case Perturbation::Parameter:
          if (p.relative) v *= nominal[p.param];
          s.params[p.param] = v;
          break;
        case Perturbation::StartPitch: s.start_pitch = v; break;
        case Perturbation::LatencySteps:
          s.latency_steps = static_cast<int>(std::floor(v + 0.5));
          v = s.latency_steps;
          break;
        case Perturbation::VertexJitter: s.vertex_jitter = v; break;
      }
      s.values.emplace_back(p.name, v);
    }
    {
      Stream a(seed, id, kAnchorStream), c(seed, id, kCarryStream), j(seed, id, kJitterSeedStream);
      if (a.uniform() < st.drag_anchor_probability) s.anchor = AnchorMode::Drag;
      else if (st.drag_anchor_probability > 0) s.anchor = AnchorMode::Reset;
      s.carry_start_anchors = c.uniform() < st.carry_start_anchors_probability;
      s.jitter_seed = j.bits();
    }
    out.push_back(std::move(s));
  }
  return out;
}

Scenario scaleScenario(const RobustnessSettings& st, const Scenario& s, double scale) {
  if (!(scale >= 0 && scale <= 4)) throw std::logic_error("scaleScenario: the scale must be in [0, 4]");
  Scenario out = s;
  const VecX nominal = st.params.initial();
  for (size_t q = 0; q < st.perturbations.size(); ++q) {
    const Perturbation& p = st.perturbations[q];
    double v = 0;
    switch (p.target) {
      case Perturbation::Parameter: {
        const double n = nominal[p.param], x = s.params[p.param];
        v = p.distribution == Distribution::LogUniform && n > 0 && x > 0 ? n * std::pow(x / n, scale) : n + scale * (x - n);
        // Beyond the drawn value (scale > 1) a stiffness, friction or scale stays above a tenth of
        // its nominal value, as a range from an identification does.
        if (isPositiveKind(st.params.params[p.param].kind) && scale > 1) v = std::max(v, 0.1 * n);
        out.params[p.param] = v;
        break;
      }
      case Perturbation::StartPitch: v = out.start_pitch = scale * s.start_pitch; break;
      case Perturbation::LatencySteps:
        out.latency_steps = static_cast<int>(std::floor(scale * s.latency_steps + 0.5));
        v = out.latency_steps;
        break;
      case Perturbation::VertexJitter: v = out.vertex_jitter = scale * s.vertex_jitter; break;
    }
    if (q < out.values.size()) out.values[q].second = v;
  }
  return out;
}

Model scenarioModel(const Model& model, const RobustnessSettings& st, const Scenario& s) {
  Model m = st.params.size() > 0 ? applyParameters(model, st.params, s.params.data()) : model;
  if (s.vertex_jitter > 0) {
    Stream rng(s.jitter_seed, 0, 0);
    for (Vec3& v : m.vertices)
      for (int a = 0; a < 3; ++a) v[a] += s.vertex_jitter * (2 * rng.uniform() - 1);
    // The broad phase's spheres must still enclose every moved vertex.
    const double grow = s.vertex_jitter * std::sqrt(3.0);
    for (VertexCluster& c : m.clusters) c.radius += grow;
    for (Body& b : m.bodies)
      if (b.vertex_end > b.vertex_begin) b.bound.radius += grow;
    m.finalize();
  }
  return m;
}

double aggregate(const RobustnessSettings& st, std::vector<double> v) {
  if (v.empty()) return 0;
  for (double& x : v)
    if (!std::isfinite(x)) x = 1e300;
  switch (st.aggregate) {
    case Aggregate::Mean: {
      double s = 0;
      for (double x : v) s += x;
      return s / v.size();
    }
    case Aggregate::Cvar: {
      const int n = static_cast<int>(v.size());
      const int worst = std::clamp(static_cast<int>(std::ceil(st.cvar_fraction * n - 1e-9)), 1, n);
      std::sort(v.begin(), v.end(), std::greater<double>());
      double s = 0;
      for (int i = 0; i < worst; ++i) s += v[i];
      return s / worst;
    }
    case Aggregate::Worst: return *std::max_element(v.begin(), v.end());
  }
  return 0;
}

double aggregateLowerBound(const RobustnessSettings& st, const std::vector<double>& known, int K, double floor) {
  std::vector<double> v = known;
  v.resize(std::max<size_t>(known.size(), static_cast<size_t>(K)), floor);
  return aggregate(st, v);
}

int feasibleNeeded(const RobustnessSettings& st, int K) {
  return std::clamp(static_cast<int>(std::ceil(st.feasible_fraction * K - 1e-9)), 0, K);
}

}  // namespace simplan
