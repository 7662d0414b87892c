#include "simplan/planner.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "simplan/error.hpp"
#include "simplan/recording.hpp"
#include "simplan/thread_pool.hpp"

namespace simplan {

namespace {
// estimateMemory's coefficients (docs/planning.md, "Memory"). Per gene: paper-ea's population, step
// sizes and asked step sizes, the asked points, and the two copies its sort makes; each coordinate of
// the population and step sizes again in the checkpoint's JSON and its text; per world, the gene
// encoded as a task and its score. Measured on 17 genes: 2.7 to 3.0 KB per gene without worlds; the
// rollout data of humanoid32 (1312 vertices, 33 bodies): 122 KB per worker and world.
constexpr double kGeneCopies = 6;
constexpr double kCheckpointBytesPerCoordinate = 2 * 48.0;
constexpr double kEvaluationBytes = 64;
constexpr double kSimDataBytesPerVertex = 80;
constexpr double kSimDataBytesPerBody = 512;
}  // namespace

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
          {"root_speed", t.root_speed},
          {"root_angular_speed", t.root_angular_speed},
          {"at_rest", t.at_rest},
          {"completed", t.completed},
          {"feasible", t.feasible},
          {"stop_reason", t.stop_reason},
          {"steps", t.steps}};
}

std::string historyCsv(const std::vector<GenerationRecord>& h) {
  std::ostringstream s;
  s << std::setprecision(17)
    << "generation,rollouts,seconds,best,generation_best,generation_median,generation_feasible,rollouts_per_second,genes,"
       "generation_rollouts,diverged_nonfinite,diverged_contact_force,level\n";
  for (const auto& r : h)
    s << r.generation << ',' << r.rollouts << ',' << r.seconds << ',' << r.best << ',' << r.generation_best << ','
      << r.generation_median << ',' << r.generation_feasible << ',' << r.rollouts_per_second << ',' << r.genes << ','
      << r.generation_rollouts << ',' << r.generation_diverged[0] << ',' << r.generation_diverged[1] << ','
      << r.level << '\n';
  return s.str();
}

std::string termsLine(const RolloutTerms& t) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.4g (1/S %.4g, P %.3g: t %.3g r %.3g f %.3g e %.3g c %.3g) t_m %.2f s %s",
                t.objective, t.inv_score, t.penalty, t.P_t, t.P_r, t.P_f, t.P_e, t.P_c, t.duration,
                t.feasible ? "feasible" : "infeasible");
  return buf;
}

json smoothToJson(const SmoothTerms& t) {
  json j = {{"objective", t.objective}, {"inv_score", t.inv_score}, {"P_f", t.P_f}, {"P_r", t.P_r}};
  for (int k = 0; k < SmoothTerms::kCount; ++k) j[SmoothTerms::name(k)] = t.g[k];
  return j;
}

json stage2Json(const RefineResult& r) {
  json seeds = json::array();
  for (const auto& s : r.seeds) {
    json rounds = json::array();
    for (const RefineRound& rr : s.rounds)
      rounds.push_back({{"radius", rr.radius}, {"ipopt_status", rr.status}, {"iterations", rr.iterations},
                        {"rollouts", rr.rollouts}, {"smoothed_before", rr.smooth_before},
                        {"smoothed_after", std::isfinite(rr.smooth_after) ? json(rr.smooth_after) : json()}, {"exact_final", rr.exact_final},
                        {"exact_after", rr.exact_after}, {"feasible_final", rr.feasible_final},
                        {"feasible_after", rr.feasible_after}, {"from_iterate", rr.from_iterate}, {"accepted", rr.accepted}});
    seeds.push_back({{"ipopt_status", s.nlp.status},
                     {"score_before", {{"objective", s.score_before.f}, {"feasible", s.score_before.feasible},
                                       {"feasible_worlds", s.feasible_before}}},
                     {"score_after", {{"objective", s.score_after.f}, {"feasible", s.score_after.feasible},
                                      {"feasible_worlds", s.feasible_after}}},
                     {"iterations", s.iterations},
                     {"rollouts", s.rollouts},
                     {"seconds", s.seconds},
                     {"accepted", s.accepted},
                     {"rounds", rounds},
                     {"smoothed_before", smoothToJson(s.smooth_before)},
                     {"smoothed_after", smoothToJson(s.smooth_after)},
                     {"exact_before", termsToJson(s.exact_before)},
                     {"exact_after", termsToJson(s.exact_after)},
                     {"gene_before", std::vector<double>(s.gene_before.data(), s.gene_before.data() + s.gene_before.size())},
                     {"gene_after", std::vector<double>(s.gene_after.data(), s.gene_after.data() + s.gene_after.size())}});
  }
  return {{"seeds", seeds}, {"worlds", r.worlds}, {"best_seed", r.best}, {"rollouts", r.rollouts},
          {"wall_seconds", r.wall_seconds}};
}

// The part of result.json that describes the final motion.
json runJson(const MotionObjective& obj, const VecX& gene, const RolloutTerms& terms) {
  const PostureTrajectory traj = obj.trajectory(gene);
  const Model& m = obj.model();
  json postures = json::array();
  for (int i = 0; i < traj.controlPostures(); ++i) {
    json p;
    for (int j = 0; j < m.nj(); ++j) p[m.joints[j].name] = traj.control()(i, j);
    postures.push_back(p);
  }
  return {{"problem", obj.problem().path},
          {"robot", m.name},
          {"feasible", terms.feasible},
          {"objective", terms.objective},
          {"terms", termsToJson(terms)},
          {"t_m", traj.duration()},
          {"gene", std::vector<double>(gene.data(), gene.data() + gene.size())},
          {"control_postures", postures}};
}

// result.json, history.csv (when given) and the final gene's best_trajectory.csv, each atomically.
void writeRunFolder(const MotionObjective& obj, const std::string& dir_name, const VecX& gene, const json& result,
                    const std::vector<GenerationRecord>* history) {
  const std::filesystem::path dir(dir_name);
  std::filesystem::create_directories(dir);
  auto d = obj.makeRolloutData();
  Recording rec(obj.model());
  obj.evaluate(gene, *d, &rec);
  rec.write((dir / "best_trajectory.csv").string());
  if (history) writeFileAtomically((dir / "history.csv").string(), historyCsv(*history));
  writeFileAtomically((dir / "result.json").string(), result.dump(2) + "\n");
}

// What the run planned against: the ensemble and the best gene in each of its worlds.
json ensembleJson(const RobustObjective& robust, const RacingOptions& racing, const PlanResult& r) {
  const RobustnessSettings& st = robust.settings();
  json worlds = json::array();
  for (int k = 0; k < robust.size(); ++k) {
    const RolloutTerms& t = r.world_terms[k];
    json values = json::object();
    for (const auto& [name, v] : robust.scenario(k).values) values[name] = v;
    worlds.push_back({{"objective", t.objective}, {"feasible", t.feasible}, {"root_distance", t.root_distance},
                      {"root_rotation", t.root_rotation}, {"stop_reason", t.stop_reason},
                      {"anchor", robust.scenario(k).anchor == AnchorMode::Drag ? "drag" : "reset"},
                      {"carry_start_anchors", robust.scenario(k).carry_start_anchors}, {"values", values}});
  }
  return {{"worlds", robust.size()},
          {"aggregate", toString(st.aggregate)},
          {"cvar_fraction", st.cvar_fraction},
          {"feasible_fraction", st.feasible_fraction},
          {"racing", racing.racing && robust.size() > 1},
          {"racing_keep", racing.keep},
          {"objective", r.robust.f},
          {"feasible", r.robust.feasible},
          {"feasible_worlds", r.feasibleWorlds()},
          {"held_out", {{"worlds", r.held_out}, {"feasible_worlds", r.held_out_feasible},
                        {"search_best_feasible_worlds", r.search_best_held_out_feasible}}},
          {"per_world", worlds}};
}

}  // namespace

WorldRollouts::WorldRollouts(const RobustObjective& obj, int threads) : obj_(obj), pool_(threads) {
  data_ = perWorker(pool_, [&] {
    std::vector<std::unique_ptr<SimData>> worlds;
    for (int k = 0; k < obj.totalWorlds(); ++k) worlds.push_back(obj.world(k).makeRolloutData());
    return worlds;
  });
}

VecX WorldRollouts::encode(const VecX& gene, int world) {
  VecX x(gene.size() + 1);
  x << gene, static_cast<double>(world);
  return x;
}

void WorldRollouts::operator()(const std::vector<VecX>& tasks, std::vector<Evaluation>& out) {
  out.assign(tasks.size(), Evaluation{});
  pool_.parallelFor(static_cast<int>(tasks.size()), [&](int i, int worker) {
    const VecX& x = tasks[i];
    const int k = static_cast<int>(x[x.size() - 1]);
    if (k < 0 || k >= obj_.totalWorlds()) throw std::logic_error("a task names a world the objective does not have");
    const RolloutTerms t = obj_.world(k).evaluate(VecX(x.head(x.size() - 1)), *data_[worker][k]);
    out[i] = Evaluation{t.objective, t.feasible, 1};
    if (t.diverged != Divergence::None) ++out[i].diverged[static_cast<int>(t.diverged) - 1];
  });
}

RolloutTerms WorldRollouts::evaluate(const VecX& gene, int world) { return obj_.world(world).evaluate(gene, *data_[0][world]); }

void WorldRollouts::forEachWorld(const std::function<void(int world, SimData& d)>& fn) {
  pool_.parallelFor(obj_.size(), [&](int k, int worker) { fn(k, *data_[worker][k]); });
}

int PlanResult::feasibleWorlds() const {
  int n = 0;
  for (const RolloutTerms& t : world_terms) n += t.feasible ? 1 : 0;
  return n;
}

HeldOutWorlds::HeldOutWorlds(const MotionObjective& nominal, unsigned long long ensemble_seed, int threads) {
  const RobustnessSettings& st = nominal.problem().robustness;
  const int n = st.heldOutWorlds();
  if (n <= 0) return;
  worlds_ = std::make_unique<RobustObjective>(
      nominal, drawScenarios(st, nominal.problem().sim.anchor, n, heldOutSeed(ensemble_seed), false), false);
  rollouts_ = std::make_unique<WorldRollouts>(*worlds_, threads);
}

HeldOutWorlds::~HeldOutWorlds() = default;

long HeldOutWorlds::feasibleIn(const VecX& gene) {
  std::vector<VecX> tasks;
  for (int k = 0; k < size(); ++k) tasks.push_back(WorldRollouts::encode(gene, k));
  std::vector<Evaluation> out;
  if (rollouts_) (*rollouts_)(tasks, out);
  return std::count_if(out.begin(), out.end(), [](const Evaluation& e) { return e.feasible; });
}

RacingOptions racingOptionsOf(const RobustnessSettings& st, const std::string& algorithm) {
  RacingOptions r;
  r.racing = st.racing;
  r.keep = st.racing_keep > 0 ? st.racing_keep : algorithm == "cmaes" ? 0.5 : 0.3;
  return r;
}

namespace {
constexpr int kStraightGenes = 4;
}  // namespace

MemoryEstimate estimateMemory(const MotionObjective& obj, const PlanOptions& options) {
  MemoryEstimate e;
  const Model& m = obj.model();
  const RobustnessSettings& rs = obj.problem().robustness;
  e.worlds = rs.enabled() ? rs.scenarios : 1;
  e.threads = options.threads > 0 ? options.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int pop = options.search.population;
  e.population = pop > 0 ? pop : defaultPopulation(options.search.algorithm);
  const double coordinate = 8.0, vector_overhead = 48.0;
  const double gene = obj.dim() * coordinate + vector_overhead;
  e.genes_bytes = e.population * (kGeneCopies * gene + kCheckpointBytesPerCoordinate * obj.dim() +
                                  e.worlds * (gene + coordinate + kEvaluationBytes));
  // The curriculum's ramped worlds have rollout data of their own.
  int ramped = 0;
  if (rs.enabled() && rs.curriculum && rs.curriculum_ramp) {
    const std::vector<int> levels = curriculumWorlds(rs, rs.scenarios);
    for (size_t l = 1; l + 1 < levels.size(); ++l) ramped += levels[l] - 1;
  }
  e.worlds_bytes = double(e.threads) * (e.worlds + ramped + rs.heldOutWorlds()) *
                   (kSimDataBytesPerVertex * m.nvertex() + kSimDataBytesPerBody * m.nbody());
  return e;
}

double availableMemoryBytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024.0;
  return 0;
}

PlanResult plan(const MotionObjective& obj, const PlanOptions& options) {
  const RobustObjective robust(obj, ensembleSeed(obj.problem(), options.search.seed));
  WorldRollouts rollouts(robust, options.threads);

  SearchOptions so = options.search;
  if (!options.out_dir.empty()) {
    std::filesystem::create_directories(options.out_dir);
    so.checkpoint = (std::filesystem::path(options.out_dir) / "checkpoint.json").string();
  }
  // The first generation holds the straight path from start to goal at durations across t_m's range:
  // where it nearly works (a turn on the spot) the search starts from a motion that completes.
  if (so.initial.empty())
    for (int i = 0; i < kStraightGenes; ++i) {
      const GeneMap& g = obj.genes();
      so.initial.push_back(obj.straightGene(g.duration_min + (g.duration_max - g.duration_min) * (i + 0.5) / kStraightGenes));
    }
  const BatchFunction local = [&](const std::vector<VecX>& x, std::vector<Evaluation>& out) { rollouts(x, out); };
  // Every round of a robust batch goes to this process's threads, or through the caller's
  // distribution (MPI) with the tasks encoded as points.
  const TaskFunction run = [&](const std::vector<VecX>& genes, const std::vector<WorldTask>& tasks,
                               std::vector<Evaluation>& out) {
    std::vector<VecX> x;
    x.reserve(tasks.size());
    for (const WorldTask& t : tasks) x.push_back(WorldRollouts::encode(genes[t.gene], t.world));
    if (options.distribute) options.distribute(x, out, local);
    else local(x, out);
  };
  const RacingOptions racing = racingOptionsOf(robust.settings(), so.algorithm);
  // The curriculum's levels (NLopt cannot score its state again, so it meets every world at once).
  const std::vector<int> level_worlds =
      so.algorithm.rfind("nlopt:", 0) == 0 ? std::vector<int>{robust.size()} : curriculumWorlds(robust.settings(), robust.size());
  int worlds_now = level_worlds.back(), level_now = -1;
  so.levels = static_cast<int>(level_worlds.size());
  so.first_level_hold = robust.settings().curriculum_hold;
  const bool handover = options.refine && options.refine_after_top_level > 0 && so.levels > 1;
  if (handover) so.top_level_generations = options.refine_after_top_level;
  so.on_level = [&](int level) {
    worlds_now = level_worlds[level];
    level_now = so.levels > 1 ? level : -1;
  };
  const BatchFunction batch = [&](const std::vector<VecX>& x, std::vector<Evaluation>& out) {
    evaluateBatch(robust, x, run, racing, out, worlds_now, level_now);
  };

  // The best gene's terms, for the progress line: evaluated again when the best changes (one rollout
  // per improvement, deterministic, so resumed and uninterrupted runs print the same).
  VecX shown_gene;
  RolloutTerms shown;
  so.on_generation = [&](const GenerationRecord& rec, const VecX& best_x) {
    if (!options.progress) return;
    if (shown_gene.size() != best_x.size() || shown_gene != best_x) {
      shown = rollouts.evaluate(best_x, 0);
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
    // A diverging rollout is scored as stopped and the search goes on, but never silently.
    for (int k = 0; k < 2; ++k)
      if (rec.generation_diverged[k] > 0)
        remaining += ", " + std::to_string(rec.generation_diverged[k]) + " rollouts diverged (" +
                     divergenceName(static_cast<Divergence>(k + 1)) + ")";
    char worlds[128] = "";
    if (robust.size() > 1)
      std::snprintf(worlds, sizeof worlds, "gen %4d  robust best %.4g over %d worlds, %.2f rollouts/gene | nominal ",
                    rec.generation, rec.best, level_worlds[rec.level], rec.genes > 0 ? double(rec.generation_rollouts) / rec.genes : 0.0);
    else
      std::snprintf(worlds, sizeof worlds, "gen %4d  best ", rec.generation);
    std::fprintf(stderr, "%s%s  | %d feasible of gen, %.0f rollouts/s, %ld rollouts, %.1f s, %s\n", worlds,
                 termsLine(shown).c_str(),
                 rec.generation_feasible, rec.rollouts_per_second, rec.rollouts, rec.seconds, remaining.c_str());
  };

  PlanResult result;
  result.threads = rollouts.threads();
  result.worlds = robust.size();
  result.search = minimize(obj.dim(), batch, so);
  result.best_gene = result.search.best_x;
  // The nominal world with the problem's own limits (the ensemble's world 0 may have a goal margin).
  result.best = obj.evaluate(result.best_gene, *obj.makeRolloutData());
  result.stage1_best = result.best;
  // A gene in every world (on this thread, with worker 0's data).
  const auto inEveryWorld = [&](const VecX& gene) {
    std::vector<RolloutTerms> terms;
    for (int k = 0; k < robust.size(); ++k) terms.push_back(rollouts.evaluate(gene, k));
    return terms;
  };
  result.world_terms = inEveryWorld(result.best_gene);
  result.robust = combineWorlds(robust.settings(), result.world_terms);
  // Each climb starts the best over, and a gene refined on fewer worlds can still be the better one
  // on all of them: a population that meets new worlds may drift from a motion with slack under every
  // limit to one that only just survives the worlds it met. So every level's best is scored on the K
  // worlds as well, and in held-out worlds that no search saw. Stage 1's answer is the one feasible in
  // the most held-out worlds, then in the most of the K, then the lowest score (mostWorldsFeasible
  // says why: a search fits the worlds it meets, and the score alone mis-ranks). The search itself
  // ranks by the score, whose relative steps paper-ea's restarts and the stall test read.
  HeldOutWorlds held(obj, ensembleSeed(obj.problem(), so.seed), options.threads);
  result.held_out = held.size();
  std::vector<std::vector<RolloutTerms>> candidates{result.world_terms};  // first: it wins a tie
  std::vector<long> held_feasible{held.feasibleIn(result.best_gene)};
  result.held_out_feasible = result.search_best_held_out_feasible = held_feasible[0];
  for (const VecX& g : result.search.level_best) {
    candidates.push_back(inEveryWorld(g));
    result.level_scores.push_back(combineWorlds(robust.settings(), candidates.back()));
    held_feasible.push_back(held.feasibleIn(g));
    result.level_held_out_feasible.push_back(held_feasible.back());
  }
  const int chosen = mostWorldsFeasible(robust.settings(), candidates, held_feasible);
  result.chosen_level = result.search.level;
  if (chosen > 0) {
    result.chosen_level = chosen - 1;
    result.best_gene = result.search.level_best[chosen - 1];
    result.world_terms = std::move(candidates[chosen]);
    result.robust = result.level_scores[chosen - 1];
    result.held_out_feasible = held_feasible[chosen];
  }
  if (result.chosen_level != result.search.level) {
    result.best = obj.evaluate(result.best_gene, *obj.makeRolloutData());
    result.stage1_best = result.best;
  }

  // With a handover, a stage 1 that never held its top level used the whole budget: no stage 2.
  const bool run_stage2 = options.refine && (!handover || result.search.stop_reason == kTopLevelHeld);
  if (options.refine && !run_stage2 && options.progress)
    std::fprintf(stderr, "stage 2 skipped: stage 1 did not hold its top level for %d generations within its budget\n",
                 options.refine_after_top_level);
  if (run_stage2) {
    std::vector<VecX> seeds;
    for (const auto& e : result.search.elite)
      if (static_cast<int>(seeds.size()) < options.refine_seeds) seeds.push_back(e.x);
    if (seeds.empty()) seeds.push_back(result.best_gene);
    RefineOptions ro = options.refine_options;
    if (handover && so.budget_seconds > 0) {
      const double left = std::max(1e-3, so.budget_seconds - result.search.wall_seconds);  // 0 would mean no limit
      ro.max_seconds = ro.max_seconds > 0 ? std::min(ro.max_seconds, left) : left;
    }
    ro.threads = options.threads;
    ro.progress = options.progress;
    // With an ensemble, stage 2 works on stage 1's robust objective over all K worlds, whatever level
    // the curriculum reached, and its answer is judged as stage 1's was: held-out worlds first.
    if (robust.size() > 1) {
      result.stage2 = refine(robust, seeds, ro);
      const long held2 = held.feasibleIn(result.stage2->best_gene);
      result.stage2_held_out_feasible = held2;
      if (mostWorldsFeasible(robust.settings(), {result.world_terms, result.stage2->best_worlds},
                             {result.held_out_feasible, held2}) == 1) {
        result.held_out_feasible = held2;
        result.best_gene = result.stage2->best_gene;
        result.best = obj.evaluate(result.best_gene, *obj.makeRolloutData());
        result.robust = result.stage2->best_score;
        result.world_terms = result.stage2->best_worlds;
      }
    } else {
      result.stage2 = refine(obj, seeds, ro);
      if (ranksBefore(result.stage2->best_terms.feasible, result.stage2->best_terms.objective, result.best.feasible,
                      result.best.objective)) {
        result.best_gene = result.stage2->best_gene;
        result.best = result.stage2->best_terms;
      }
    }
  }
  if (robust.size() == 1) result.robust = Evaluation{result.best.objective, result.best.feasible, 1};

  if (!options.out_dir.empty()) {
    json j = runJson(obj, result.best_gene, result.best);
    const SearchSummary& s = result.search;
    j["algorithm"] = s.algorithm;
    j["seed"] = so.seed;
    j["threads"] = result.threads;
    j["ranks"] = options.ranks;
    j["population"] = so.population;
    j["rollouts"] = s.rollouts;
    j["generations"] = s.generations;
    j["wall_seconds"] = s.wall_seconds;
    j["stop_reason"] = s.stop_reason;
    j["first_feasible_rollouts"] = s.first_feasible_rollouts;
    j["first_feasible_seconds"] = s.first_feasible_seconds;
    j["resumed"] = s.resumed;
    j["elite"] = json::array();
    for (const auto& e : s.elite)
      j["elite"].push_back({{"objective", e.f}, {"feasible", e.feasible},
                            {"gene", std::vector<double>(e.x.data(), e.x.data() + e.x.size())}});
    j["evaluations"] = s.evaluations;
    j["diverged_rollouts"] = {{divergenceName(Divergence::NonFinite), s.diverged[0]},
                              {divergenceName(Divergence::ContactForce), s.diverged[1]}};
    j["rollouts_per_gene"] = s.evaluations > 0 ? double(s.rollouts) / s.evaluations : 0.0;
    j["ensemble"] = ensembleJson(robust, racing, result);
    // The lower levels' worlds are ramped only where there are lower levels between 0 and the top.
    const bool ramped = robust.settings().curriculum_ramp && level_worlds.size() > 2;
    j["ensemble"]["curriculum"] = {{"worlds_per_level", level_worlds}, {"ramp", ramped}, {"level_reached", s.level}};
    json level_scores = json::array();
    for (size_t i = 0; i < result.level_scores.size(); ++i)
      level_scores.push_back({{"objective", result.level_scores[i].f}, {"feasible", result.level_scores[i].feasible},
                              {"held_out_feasible", result.level_held_out_feasible[i]}});
    j["ensemble"]["curriculum"]["level_best"] = level_scores;
    j["ensemble"]["curriculum"]["chosen_level"] = result.chosen_level;
    j["stage1"] = {{"objective", result.stage1_best.objective}, {"feasible", result.stage1_best.feasible}};
    if (result.stage2) {
      j["stage2"] = stage2Json(*result.stage2);
      if (robust.size() > 1) j["stage2"]["held_out_feasible"] = result.stage2_held_out_feasible;
    }
    writeRunFolder(obj, options.out_dir, result.best_gene, j, &result.search.history);
  }
  return result;
}

namespace {

std::string resultPath(const std::string& run_dir) { return (std::filesystem::path(run_dir) / "result.json").string(); }

json readResult(const std::string& run_dir) {
  const std::string path = resultPath(run_dir);
  std::ifstream in(path);
  if (!in) throw Error(path, 0, "", "cannot open file (is this a planning run's folder?)");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw Error(path, 0, "", std::string("not a planning result: ") + e.what());
  }
}

std::vector<VecX> eliteGenes(const json& j, const std::string& path, int count) {
  std::vector<VecX> genes;
  try {
    if (j.contains("elite"))
      for (const auto& e : j.at("elite")) {
        if (static_cast<int>(genes.size()) >= count) break;
        const auto g = e.at("gene").get<std::vector<double>>();
        genes.push_back(Eigen::Map<const VecX>(g.data(), static_cast<Eigen::Index>(g.size())));
      }
    if (genes.empty()) {
      const auto g = j.at("gene").get<std::vector<double>>();
      genes.push_back(Eigen::Map<const VecX>(g.data(), static_cast<Eigen::Index>(g.size())));
    }
  } catch (const json::exception& e) {
    throw Error(path, 0, "", std::string("not a planning result: ") + e.what());
  }
  return genes;
}

}  // namespace

std::vector<VecX> eliteGenesOf(const std::string& run_dir, int count) {
  return eliteGenes(readResult(run_dir), resultPath(run_dir), count);
}

RefineRunResult refineRun(const MotionObjective& obj, const std::string& run_dir, const std::string& out_dir, int seeds,
                          const RefineOptions& options) {
  const std::string path = resultPath(run_dir);
  const json run = readResult(run_dir);
  const std::vector<VecX> genes = eliteGenes(run, path, seeds);
  for (const VecX& g : genes)
    if (g.size() != obj.dim())
      throw Error(path, 0, "gene",
                  "has " + std::to_string(g.size()) + " values but the problem has " + std::to_string(obj.dim()) +
                      " genes: the run was made for another problem");
  // The run's own ensemble (its search seed draws it), so that stage 2 continues on the objective
  // stage 1 optimized.
  unsigned long long search_seed = obj.problem().search.seed;
  try {
    if (run.contains("seed")) search_seed = run.at("seed").get<unsigned long long>();
  } catch (const json::exception& e) {
    throw Error(path, 0, "seed", std::string("not a planning result: ") + e.what());
  }
  const RobustObjective robust(obj, ensembleSeed(obj.problem(), search_seed));
  RefineRunResult out;
  out.refine = robust.size() > 1 ? refine(robust, genes, options) : refine(obj, genes, options);
  const RefineResult& r = out.refine;
  // As plan --refine decides: stage 2's answer only if it is feasible in as many held-out worlds as
  // the first seed (on a tie it already comes first over the K worlds: no seed ends after its start).
  out.gene = r.best_gene;
  HeldOutWorlds held(obj, ensembleSeed(obj.problem(), search_seed), options.threads);
  out.held_out = held.size();
  if (robust.size() > 1 && held.size() > 0) {
    out.seed_held_out_feasible = held.feasibleIn(genes.front());
    out.answer_held_out_feasible = held.feasibleIn(r.best_gene);
    out.kept_seed = out.seed_held_out_feasible > out.answer_held_out_feasible;
    if (out.kept_seed) out.gene = genes.front();
  }
  if (!out_dir.empty()) {
    // The nominal world with the problem's own limits (the ensemble's world 0 may have a goal margin).
    const RolloutTerms nominal = robust.size() > 1 ? obj.evaluate(out.gene, *obj.makeRolloutData()) : r.best_terms;
    json j = runJson(obj, out.gene, nominal);
    j["source_run"] = run_dir;
    j["seed"] = search_seed;  // the ensemble's, and what the robustness check's fresh worlds avoid
    j["stage1"] = {{"objective", r.seeds.front().score_before.f}, {"feasible", r.seeds.front().score_before.feasible}};
    j["stage2"] = stage2Json(r);
    if (out.held_out > 0)
      j["stage2"]["held_out"] = {{"worlds", out.held_out}, {"seed_feasible", out.seed_held_out_feasible},
                                 {"answer_feasible", out.answer_held_out_feasible}, {"kept_seed", out.kept_seed}};
    writeRunFolder(obj, out_dir, out.gene, j, nullptr);
  }
  return out;
}

}  // namespace simplan
