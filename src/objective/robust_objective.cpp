#include "simplan/robust_objective.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "simplan/error.hpp"

namespace simplan {

struct RobustObjective::World {
  Model model;
  Problem problem;
  std::unique_ptr<MotionObjective> objective;
};

RobustObjective::RobustObjective(const MotionObjective& nominal, unsigned long long seed)
    : nominal_(nominal), settings_(nominal.problem().robustness) {
  scenarios_ = drawScenarios(settings_, nominal.problem().sim.anchor, std::max(1, settings_.scenarios), seed, true);
  build(true, settings_.goal_margin);
  buildRamp(settings_.goal_margin);
}

RobustObjective::RobustObjective(const MotionObjective& nominal, std::vector<Scenario> scenarios, bool include_nominal)
    : nominal_(nominal), settings_(nominal.problem().robustness) {
  if (include_nominal) {
    scenarios_ = drawScenarios(settings_, nominal.problem().sim.anchor, 1, 0, true);
    for (Scenario& s : scenarios) scenarios_.push_back(std::move(s));
  } else {
    scenarios_ = std::move(scenarios);
  }
  if (scenarios_.empty()) throw Error("", 0, "scenarios", "a robust objective needs at least one world");
  build(include_nominal, 1.0);
}

RobustObjective::~RobustObjective() = default;

void RobustObjective::build(bool include_nominal, double margin) {
  for (size_t k = 0; k < scenarios_.size(); ++k) {
    if (k == 0 && include_nominal && margin == 1.0) worlds_.push_back(&nominal_);
    else addWorld(scenarios_[k], margin);
  }
}

void RobustObjective::buildRamp(double margin) {
  const std::vector<int> levels = curriculumWorlds(settings_, size());
  level_offset_.assign(levels.size(), -1);
  if (!settings_.curriculum_ramp) return;
  const int top = static_cast<int>(levels.size()) - 1;
  for (int level = 1; level < top; ++level) {
    level_offset_[level] = totalWorlds();
    for (int k = 1; k < levels[level]; ++k) addWorld(scaleScenario(settings_, scenarios_[k], double(level) / top), margin);
  }
}

int RobustObjective::levelWorld(int level, int k) const {
  if (k < 0 || k >= size()) throw std::logic_error("levelWorld: no such world");
  if (k == 0 || level < 0 || level >= static_cast<int>(level_offset_.size()) || level_offset_[level] < 0) return k;
  return level_offset_[level] + k - 1;
}

void RobustObjective::addWorld(const Scenario& s, double margin) {
  const Model& m = nominal_.model();
  auto w = std::make_unique<World>();
  w->model = scenarioModel(m, settings_, s);
  w->problem = nominal_.problem();
  w->problem.start_pitch += s.start_pitch;
  w->problem.sim.anchor = s.anchor;
  w->problem.objective.root_position.soft *= margin;
  w->problem.objective.root_rotation.soft *= margin;
  RolloutConditions c;
  c.joint_offset = calibrationOf(m, settings_.params, s.params.data()).joint_offset;
  c.latency_steps = s.latency_steps;
  c.carry_start_anchors = s.carry_start_anchors;
  w->objective = std::make_unique<MotionObjective>(w->model, w->problem, std::move(c));
  worlds_.push_back(w->objective.get());
  owned_.push_back(std::move(w));
}

double RobustObjective::floor(const VecX& gene) const {
  return nominal_.problem().objective.w_t * nominal_.trajectory(gene).duration();
}

Evaluation combineWorlds(const RobustnessSettings& st, int K, const std::vector<double>& f, int feasible) {
  Evaluation e;
  e.f = aggregate(st, f);
  e.feasible = feasible >= feasibleNeeded(st, K);
  e.rollouts = static_cast<int>(f.size());
  return e;
}

Evaluation combineWorlds(const RobustnessSettings& st, const std::vector<RolloutTerms>& worlds) {
  std::vector<double> f;
  int feasible = 0;
  for (const RolloutTerms& t : worlds) {
    f.push_back(t.objective);
    feasible += t.feasible ? 1 : 0;
  }
  return combineWorlds(st, static_cast<int>(worlds.size()), f, feasible);
}

long feasibleWorlds(const std::vector<RolloutTerms>& worlds) {
  return std::count_if(worlds.begin(), worlds.end(), [](const RolloutTerms& t) { return t.feasible; });
}

int mostWorldsFeasible(const RobustnessSettings& st, const std::vector<std::vector<RolloutTerms>>& candidates,
                       const std::vector<long>& held_out_feasible) {
  int best = -1;
  long best_n = -1, best_h = -1;
  double best_f = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const long n = feasibleWorlds(candidates[i]);
    const long h = i < held_out_feasible.size() ? held_out_feasible[i] : 0;
    const double f = combineWorlds(st, candidates[i]).f;
    if (best < 0 || h > best_h || (h == best_h && ranksBefore(n, f, best_n, best_f)))
      best = static_cast<int>(i), best_n = n, best_h = h, best_f = f;
  }
  return best;
}

std::vector<int> curriculumWorlds(const RobustnessSettings& st, int K) {
  std::vector<int> worlds;
  if (st.curriculum)
    for (int k = 1; k < K; k *= 2) worlds.push_back(k);
  worlds.push_back(K);
  return worlds;
}

unsigned long long ensembleSeed(const Problem& p, unsigned long long search_seed) {
  return p.robustness.seed != 0 ? p.robustness.seed : search_seed;
}

unsigned long long heldOutSeed(unsigned long long ensemble_seed) {
  // Any fixed odd multiplier other than freshSeed's, so the three sets of worlds never coincide.
  return ensemble_seed * 0xD1B54A32D192ED03ull + 0x8BB84B93962EACC9ull;
}

void evaluateBatch(const RobustObjective& obj, const std::vector<VecX>& genes, const TaskFunction& run,
                   const RacingOptions& options, std::vector<Evaluation>& out, int worlds, int level) {
  if (worlds < 0 || worlds > obj.size()) throw std::logic_error("evaluateBatch: more worlds than the objective has");
  const TaskFunction at_level = [&](const std::vector<VecX>& g, const std::vector<WorldTask>& tasks,
                                    std::vector<Evaluation>& o) {
    std::vector<WorldTask> mapped = tasks;
    for (WorldTask& t : mapped) t.world = obj.levelWorld(level, t.world);
    run(g, mapped, o);
  };
  evaluateBatch(obj.settings(), worlds > 0 ? worlds : obj.size(), [&](int i) { return obj.floor(genes[i]); }, genes,
                level >= 0 ? at_level : run, options, out);
}

void evaluateBatch(const RobustnessSettings& st, int K, const std::function<double(int)>& floor,
                   const std::vector<VecX>& genes, const TaskFunction& run, const RacingOptions& options,
                   std::vector<Evaluation>& out) {
  const int n = static_cast<int>(genes.size());
  out.assign(n, Evaluation{});
  if (n == 0) return;
  std::vector<std::vector<double>> f(n);
  std::vector<int> feasible(n, 0);
  std::vector<std::array<int, 2>> diverged(n);
  std::vector<WorldTask> tasks;
  std::vector<Evaluation> results;
  auto runTasks = [&] {
    run(genes, tasks, results);
    if (results.size() != tasks.size()) throw std::logic_error("task function returned the wrong number of values");
    for (size_t t = 0; t < tasks.size(); ++t) {
      const WorldTask& w = tasks[t];
      f[w.gene].push_back(std::isfinite(results[t].f) ? results[t].f : 1e300);
      feasible[w.gene] += results[t].feasible ? 1 : 0;
      for (size_t r = 0; r < diverged[w.gene].size(); ++r) diverged[w.gene][r] += results[t].diverged[r];
    }
    tasks.clear();
  };

  // Every gene's nominal world first.
  for (int i = 0; i < n; ++i) tasks.push_back({i, 0});
  runTasks();
  const bool race = options.racing && K > 1;
  if (!race) {
    for (int k = 1; k < K; ++k)
      for (int i = 0; i < n; ++i) tasks.push_back({i, k});
    runTasks();
    for (int i = 0; i < n; ++i) out[i] = combineWorlds(st, K, f[i], feasible[i]), out[i].diverged = diverged[i];
    return;
  }

  // The best `keep` of the batch by their nominal score are scored in full: the m-th best of the
  // completed scores is the bar a gene must still be able to pass.
  const int m = std::clamp(static_cast<int>(std::ceil(options.keep * n - 1e-9)), 1, n);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return f[a][0] < f[b][0]; });
  for (int r = 0; r < m; ++r)
    for (int k = 1; k < K; ++k) tasks.push_back({order[r], k});
  runTasks();
  std::vector<double> done;  // completed scores
  for (int r = 0; r < m; ++r) {
    out[order[r]] = combineWorlds(st, K, f[order[r]], feasible[order[r]]);
    done.push_back(out[order[r]].f);
  }
  // The others meet the worlds that scored worst on those first: their bounds then rise fastest.
  std::vector<double> hurt(K, 0.0);
  for (int r = 0; r < m; ++r)
    for (int k = 1; k < K; ++k) hurt[k] += f[order[r]][k] / m;
  std::vector<int> worlds;
  for (int k = 1; k < K; ++k) worlds.push_back(k);
  std::stable_sort(worlds.begin(), worlds.end(), [&](int a, int b) { return hurt[a] > hurt[b]; });
  auto bar = [&] {
    std::nth_element(done.begin(), done.begin() + (m - 1), done.end());
    return done[m - 1];
  };
  std::vector<int> alive(order.begin() + m, order.end());
  while (!alive.empty()) {
    const double T = bar();
    std::vector<int> next;
    for (int i : alive) {
      const double lb = aggregateLowerBound(st, f[i], K, floor(i));
      if (lb > T) {  // it cannot rank among the best m any more
        out[i] = Evaluation{lb, false, static_cast<int>(f[i].size())};
        continue;
      }
      next.push_back(i);
    }
    alive.swap(next);
    for (int i : alive) tasks.push_back({i, worlds[f[i].size() - 1]});
    if (tasks.empty()) break;
    runTasks();
    next.clear();
    for (int i : alive) {
      if (static_cast<int>(f[i].size()) < K) {
        next.push_back(i);
        continue;
      }
      out[i] = combineWorlds(st, K, f[i], feasible[i]);
      done.push_back(out[i].f);
    }
    alive.swap(next);
  }
  for (int i = 0; i < n; ++i) out[i].diverged = diverged[i];
}

}  // namespace simplan
