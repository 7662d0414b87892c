#include "simplan/robustness_report.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <iomanip>
#include <sstream>

#include "simplan/error.hpp"
#include "simplan/planner.hpp"

namespace simplan {

unsigned long long freshSeed(unsigned long long search_seed) {
  // Any fixed odd offset: the planning ensemble draws from search_seed itself.
  return search_seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull;
}

namespace {

WorldOutcome outcome(const Scenario& s, const RolloutTerms& t, const EngineReplay& e) {
  WorldOutcome o;
  o.scenario = s;
  o.terms = t;
  o.judged = e;
  o.reached = e.reached;
  o.fall_time = e.fell ? e.fall_time : -1;
  return o;
}

}  // namespace

RobustnessCheck checkRobustness(const MotionObjective& nominal, const VecX& gene, const RobustnessCheckOptions& o) {
  if (o.scenarios < 1) throw Error("", 0, "--scenarios", "must be at least 1");
  if (gene.size() != nominal.dim())
    throw Error("", 0, "gene", "has " + std::to_string(gene.size()) + " values but the problem has " +
                                   std::to_string(nominal.dim()) + " genes");
  const RobustnessSettings& st = nominal.problem().robustness;
  RobustnessCheck c;
  c.seed = o.seed != 0 ? o.seed : freshSeed(o.run_seed);
  for (const Perturbation& p : st.perturbations) c.quantities.push_back(p.name);
  c.soft_position = nominal.problem().objective.root_position.soft;
  c.soft_rotation = nominal.problem().objective.root_rotation.soft;

  const RobustObjective worlds(nominal, drawScenarios(st, nominal.problem().sim.anchor, o.scenarios, c.seed, false), true);
  std::vector<RolloutTerms> terms(worlds.size());
  std::vector<EngineReplay> judged(worlds.size());
  // Every world runs the whole motion and the longest settle the objective allows.
  const Problem& p = nominal.problem();
  const long steps = std::lround((nominal.trajectory(gene).duration() + p.space.settle_max_time) / p.sim.dt);
  WorldRollouts(worlds, o.threads).forEachWorld([&](int k, SimData& d) {
    terms[k] = worlds.world(k).evaluate(gene, d);
    judged[k] = judgeGene(worlds.world(k), gene, steps, d);
  });
  c.nominal = outcome(worlds.scenario(0), terms[0], judged[0]);
  for (int k = 1; k < worlds.size(); ++k) {
    c.worlds.push_back(outcome(worlds.scenario(k), terms[k], judged[k]));
    c.reached += c.worlds.back().reached ? 1 : 0;
  }
  c.success_rate = double(c.reached) / o.scenarios;

  if (o.mujoco) {
    try {
      c.mujoco = replayGeneInMujoco(nominal, gene).mujoco;
      c.mujoco_run = true;
    } catch (const std::exception& e) {
      c.mujoco_error = e.what();
    }
  }
  return c;
}

std::string robustnessCsv(const RobustnessCheck& c) {
  std::ostringstream s;
  s << std::setprecision(10)
    << "world,reached,feasible,fall_time,goal_error,root_distance,root_rotation,objective,anchor,carry_start_anchors";
  for (const std::string& q : c.quantities) s << ',' << q;
  s << '\n';
  auto row = [&](int index, const WorldOutcome& w) {
    s << index << ',' << (w.reached ? 1 : 0) << ',' << (w.terms.feasible ? 1 : 0) << ',' << w.fall_time << ','
      << std::max(w.judged.root_distance / c.soft_position, w.judged.root_rotation / c.soft_rotation) << ','
      << w.judged.root_distance << ',' << w.judged.root_rotation << ',' << w.terms.objective << ','
      << (w.scenario.anchor == AnchorMode::Drag ? "drag" : "reset") << ',' << (w.scenario.carry_start_anchors ? 1 : 0);
    for (const auto& [name, v] : w.scenario.values) s << ',' << v;
    s << '\n';
  };
  row(0, c.nominal);
  for (size_t k = 0; k < c.worlds.size(); ++k) row(static_cast<int>(k + 1), c.worlds[k]);
  return s.str();
}

std::string robustnessJson(const RobustnessCheck& c) {
  using json = nlohmann::ordered_json;
  json worlds = json::array();
  for (const WorldOutcome& w : c.worlds)
    worlds.push_back({{"reached", w.reached}, {"feasible", w.terms.feasible}, {"fall_time", w.fall_time},
                      {"root_distance", w.judged.root_distance}, {"root_rotation", w.judged.root_rotation},
                      {"root_position", {w.judged.root_position[0], w.judged.root_position[1], w.judged.root_position[2]}},
                      {"fall_reason", w.judged.fall_reason}, {"objective", w.terms.objective},
                      {"objective_stop_reason", w.terms.stop_reason}});
  json j = {{"scenarios", c.worlds.size()},
            {"seed", c.seed},
            {"reached", c.reached},
            {"success_rate", c.success_rate},
            {"nominal", {{"reached", c.nominal.reached}, {"feasible", c.nominal.terms.feasible},
                         {"root_position", {c.nominal.judged.root_position[0], c.nominal.judged.root_position[1],
                                            c.nominal.judged.root_position[2]}},
                         {"root_distance", c.nominal.judged.root_distance}, {"fall_reason", c.nominal.judged.fall_reason}}},
            {"quantities", c.quantities}};
  if (c.mujoco_run)
    j["mujoco"] = {{"reached", c.mujoco.reached}, {"fell", c.mujoco.fell}, {"fall_time", c.mujoco.fall_time},
                   {"fall_reason", c.mujoco.fall_reason}, {"root_distance", c.mujoco.root_distance},
                   {"root_rotation", c.mujoco.root_rotation}};
  else if (!c.mujoco_error.empty())
    j["mujoco"] = {{"error", c.mujoco_error}};
  j["worlds"] = worlds;
  return j.dump(2);
}

}  // namespace simplan
