#include "simplan/planner.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <sstream>

#include "simplan/error.hpp"
#include "simplan/recording.hpp"
#include "simplan/thread_pool.hpp"

namespace simplan {

SearchOptions searchOptionsOf(const Problem& p) {
  SearchOptions o;
  o.algorithm = p.search.algorithm;
  o.seed = p.search.seed;
  o.population = p.search.population;
  o.budget_rollouts = p.search.budget_rollouts;
  o.budget_seconds = p.search.budget_seconds;
  o.stagnation_generations = p.search.stagnation_generations;
  o.stagnation_tolerance = p.search.stagnation_tolerance;
  return o;
}

namespace {

using json = nlohmann::json;

json termsToJson(const RolloutTerms& t) {
  return {{"objective", t.objective},
          {"inv_score", t.inv_score},
          {"penalty", t.penalty},
          {"duration", t.duration},
          {"torque_term", t.torque_term},
          {"velocity_term", t.velocity_term},
          {"P_t", t.P_t},
          {"P_r", t.P_r},
          {"P_f", t.P_f},
          {"P_e", t.P_e},
          {"P_c", t.P_c},
          {"root_distance", t.root_distance},
          {"root_rotation", t.root_rotation},
          {"simulated_time", t.simulated_time},
          {"total_time", t.total_time},
          {"completed", t.completed},
          {"feasible", t.feasible},
          {"stop_reason", t.stop_reason},
          {"steps", t.steps}};
}

std::string historyCsv(const std::vector<GenerationRecord>& h) {
  std::ostringstream s;
  s << std::setprecision(17)
    << "generation,rollouts,seconds,best,generation_best,generation_median,generation_feasible,rollouts_per_second\n";
  for (const auto& r : h)
    s << r.generation << ',' << r.rollouts << ',' << r.seconds << ',' << r.best << ',' << r.generation_best << ','
      << r.generation_median << ',' << r.generation_feasible << ',' << r.rollouts_per_second << '\n';
  return s.str();
}

std::string termsLine(const RolloutTerms& t) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.4g (1/S %.4g, P %.3g: t %.3g r %.3g f %.3g e %.3g c %.3g) t_m %.2f s %s",
                t.objective, t.inv_score, t.penalty, t.P_t, t.P_r, t.P_f, t.P_e, t.P_c, t.duration,
                t.feasible ? "feasible" : "infeasible");
  return buf;
}

}  // namespace

PlanResult plan(const MotionObjective& obj, const PlanOptions& options) {
  ThreadPool pool(options.threads);
  std::vector<std::unique_ptr<SimData>> data;
  for (int w = 0; w < pool.size(); ++w) data.push_back(obj.makeRolloutData());

  SearchOptions so = options.search;
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    so.checkpoint = (std::filesystem::path(options.out_dir) / "checkpoint.json").string();
  }
  const BatchFunction batch = [&](const std::vector<VecX>& x, std::vector<Evaluation>& out) {
    out.assign(x.size(), Evaluation{});
    pool.parallelFor(static_cast<int>(x.size()), [&](int i, int worker) {
      const RolloutTerms t = obj.evaluate(x[i], *data[worker]);
      out[i] = Evaluation{t.objective, t.feasible};
    });
  };

  // The best gene's terms, for the progress line: evaluated again when the best changes (one rollout
  // per improvement, deterministic, so resumed and uninterrupted runs print the same).
  VecX shown_gene;
  RolloutTerms shown;
  so.on_generation = [&](const GenerationRecord& rec, const VecX& best_x) {
    if (!options.progress) return;
    if (shown_gene.size() != best_x.size() || shown_gene != best_x) {
      shown = obj.evaluate(best_x, *data[0]);
      shown_gene = best_x;
    }
    std::string remaining;
    if (so.budget_seconds > 0)
      remaining = std::to_string(static_cast<long>(std::max(0.0, so.budget_seconds - rec.seconds))) + " s left";
    if (so.budget_rollouts > 0) {
      const long left = std::max(0L, so.budget_rollouts - rec.rollouts);
      const double eta = rec.rollouts_per_second > 0 ? left / rec.rollouts_per_second : 0;
      if (!remaining.empty()) remaining += ", ";
      remaining += std::to_string(left) + " rollouts left (~" + std::to_string(static_cast<long>(eta)) + " s)";
    }
    if (remaining.empty()) remaining = "until stagnation";
    std::fprintf(stderr, "gen %4d  best %s  | %d feasible of gen, %.0f rollouts/s, %ld rollouts, %.1f s, %s\n",
                 rec.generation, termsLine(shown).c_str(), rec.generation_feasible, rec.rollouts_per_second,
                 rec.rollouts, rec.seconds, remaining.c_str());
  };

  PlanResult result;
  result.threads = pool.size();
  result.search = minimize(obj.dim(), batch, so);
  result.best_gene = result.search.best_x;

  Recording rec(obj.model());
  result.best = obj.evaluate(result.best_gene, *data[0], &rec);

  if (!options.out_dir.empty()) {
    const std::filesystem::path dir(options.out_dir);
    rec.write((dir / "best_trajectory.csv").string());
    writeFileAtomically((dir / "history.csv").string(), historyCsv(result.search.history));

    const PostureTrajectory traj = obj.trajectory(result.best_gene);
    const Model& m = obj.model();
    json postures = json::array();
    for (int i = 0; i < traj.controlPostures(); ++i) {
      json p;
      for (int j = 0; j < m.nj(); ++j) p[m.joints[j].name] = traj.control()(i, j);
      postures.push_back(p);
    }
    const SearchSummary& s = result.search;
    json j;
    j["problem"] = obj.problem().path;
    j["robot"] = m.name;
    j["algorithm"] = s.algorithm;
    j["seed"] = so.seed;
    j["threads"] = result.threads;
    j["population"] = so.population;
    j["feasible"] = result.best.feasible;
    j["objective"] = result.best.objective;
    j["terms"] = termsToJson(result.best);
    j["t_m"] = traj.duration();
    j["gene"] = std::vector<double>(result.best_gene.data(), result.best_gene.data() + result.best_gene.size());
    j["control_postures"] = postures;
    j["rollouts"] = s.rollouts;
    j["generations"] = s.generations;
    j["wall_seconds"] = s.wall_seconds;
    j["stop_reason"] = s.stop_reason;
    j["first_feasible_rollouts"] = s.first_feasible_rollouts;
    j["first_feasible_seconds"] = s.first_feasible_seconds;
    j["resumed"] = s.resumed;
    writeFileAtomically((dir / "result.json").string(), j.dump(2) + "\n");
  }
  return result;
}

}  // namespace simplan
