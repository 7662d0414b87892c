// minimize(): the driver shared by every stage-1 algorithm. It owns what is common to all of them
// (budgets, stagnation, the best point, the per-generation history, checkpoints and resume) so
// that an algorithm is only its proposal rule (solvers/algorithm.hpp).
#include "simplan/search.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "simplan/error.hpp"
#include "simplan/recording.hpp"
#include "solvers/algorithm.hpp"

namespace simplan {

namespace solvers {

nlohmann::json toJson(const VecX& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

VecX vecFromJson(const nlohmann::json& j) {
  const auto v = j.get<std::vector<double>>();
  return Eigen::Map<const VecX>(v.data(), static_cast<Eigen::Index>(v.size()));
}

VecX vecFromJson(const nlohmann::json& j, Eigen::Index n, const char* what) {
  VecX v = vecFromJson(j);
  if (v.size() != n)
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(v.size()) + " values, not " + std::to_string(n));
  return v;
}

// A damaged or foreign checkpoint (a key missing, a value of the wrong type or size) is the user's
// file, not an internal error.
[[noreturn]] void unreadableCheckpoint(const std::string& file, const char* key, const std::exception& e) {
  throw Error(file, 0, key, std::string("unreadable checkpoint: ") + e.what());
}

nlohmann::json jsonNumber(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
double numberFromJson(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::infinity() : j.get<double>();
}

double reflectIntoUnit(double x) {
  if (!std::isfinite(x)) return 0.5;
  x = std::fmod(std::abs(x), 2.0);
  return x > 1 ? 2 - x : x;
}

}  // namespace solvers

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
constexpr const char* kFormat = "simplan-search-checkpoint/1";

// The NLopt algorithm an "nlopt:NAME" names: NAME as NLopt spells it (GN_ISRES), or without its
// prefix (ISRES), trying the global derivative-free, then the local derivative-free families.
nlopt_algorithm nloptAlgorithm(const std::string& name) {
  for (const std::string& candidate : {name, "GN_" + name, "LN_" + name, "GN_" + name + "_LOCAL"}) {
    const nlopt_algorithm a = nlopt_algorithm_from_string(candidate.c_str());
    if (static_cast<int>(a) >= 0) {
      const std::string full = nlopt_algorithm_to_string(a);
      if (full.rfind("GD_", 0) == 0 || full.rfind("LD_", 0) == 0)
        throw Error("", 0, "algorithm", "nlopt:" + name + " needs gradients; stage 1 has none");
      return a;
    }
  }
  throw Error("", 0, "algorithm", "NLopt has no algorithm '" + name + "' (try ISRES, CRS2_LM, ESCH, DIRECT_L, SBPLX)");
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

json recordToJson(const GenerationRecord& r) {
  return {r.generation, r.rollouts, r.best, r.generation_best, r.generation_median, r.generation_feasible, r.seconds,
          r.rollouts_per_second, r.genes, r.generation_rollouts, r.generation_diverged[0], r.generation_diverged[1],
          r.level};
}

GenerationRecord recordFromJson(const json& j) {
  GenerationRecord r;
  r.generation = j.at(0).get<int>();
  r.rollouts = j.at(1).get<long>();
  r.best = j.at(2).get<double>();
  r.generation_best = j.at(3).get<double>();
  r.generation_median = j.at(4).get<double>();
  r.generation_feasible = j.at(5).get<int>();
  r.seconds = j.at(6).get<double>();
  r.rollouts_per_second = j.at(7).get<double>();
  if (j.size() > 9) r.genes = j.at(8).get<int>(), r.generation_rollouts = j.at(9).get<long>();
  if (j.size() > 11) r.generation_diverged = {j.at(10).get<int>(), j.at(11).get<int>()};
  if (j.size() > 12) r.level = j.at(12).get<int>();
  return r;
}

// Everything of a run that is not the algorithm's own state.
struct Driver {
  const SearchOptions& opt;
  int dim;
  const BatchFunction& f;
  SearchSummary s;
  Clock::time_point start = Clock::now();
  double seconds_before = 0;  // of the runs this one resumes
  double stall_best = std::numeric_limits<double>::infinity();
  int stall = 0;

  Driver(const SearchOptions& o, int d, const BatchFunction& fn) : opt(o), dim(d), f(fn) {
    s.algorithm = o.algorithm;
    s.best = std::numeric_limits<double>::infinity();
    s.best_x = VecX::Constant(d, 0.5);
  }

  double elapsed() const { return seconds_before + std::chrono::duration<double>(Clock::now() - start).count(); }

  // Why the run must stop before another generation, or "".
  std::string budgetStop() const {
    if (opt.budget_rollouts > 0 && s.rollouts >= opt.budget_rollouts) return "budget (rollouts)";
    if (opt.budget_seconds > 0 && elapsed() >= opt.budget_seconds) return "budget (seconds)";
    if (opt.stagnation_generations > 0 && stall >= opt.stagnation_generations) return "stagnation";
    if (opt.top_level_generations > 0 && opt.levels > 1 && topLevelGenerations() >= opt.top_level_generations)
      return kTopLevelHeld;
    return "";
  }

  // Whether the level may rise after a generation that held a feasible point: above level 0 at once,
  // at level 0 once SearchOptions::first_level_hold of its generations held one.
  bool mayClimb() const {
    if (s.level + 1 >= opt.levels) return false;
    if (s.level > 0) return true;
    return std::count_if(s.history.begin(), s.history.end(), [](const GenerationRecord& r) {
             return r.level == 0 && r.generation_feasible > 0;
           }) >= opt.first_level_hold;
  }

  // Generations scored at the curriculum's top level, its rescoring generation included.
  int topLevelGenerations() const {
    return static_cast<int>(std::count_if(s.history.begin(), s.history.end(),
                                          [&](const GenerationRecord& r) { return r.level == opt.levels - 1; }));
  }

  // How many of n points the rollout budget still allows, at the rollouts per point seen so far (a
  // robust evaluation costs one rollout per world it reached).
  size_t allowed(size_t n) const {
    if (opt.budget_rollouts <= 0) return n;
    const long left = opt.budget_rollouts - s.rollouts;
    if (left <= 0) return 0;
    const double per_point = s.evaluations > 0 ? double(s.rollouts) / s.evaluations : 1.0;
    return static_cast<size_t>(std::clamp<long>(static_cast<long>(left / per_point), 1, static_cast<long>(n)));
  }

  // Evaluates x, folding the values into the best point; returns the values.
  std::vector<double> evaluate(const std::vector<VecX>& x, GenerationRecord& rec) {
    const auto t0 = Clock::now();
    std::vector<Evaluation> out;
    f(x, out);
    if (out.size() != x.size()) throw std::logic_error("batch function returned the wrong number of values");
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    std::vector<double> values(x.size());
    long simulated = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      values[i] = std::isfinite(out[i].f) ? out[i].f : std::numeric_limits<double>::max();
      const int cost = std::max(1, out[i].rollouts);
      s.rollouts += cost;
      simulated += cost;
      ++s.evaluations;
      ++rec.genes;
      rec.generation_rollouts += cost;
      for (size_t k = 0; k < s.diverged.size(); ++k) {
        s.diverged[k] += out[i].diverged[k];
        rec.generation_diverged[k] += out[i].diverged[k];
      }
      if (out[i].feasible) {
        ++rec.generation_feasible;
        // Feasible at the curriculum's top level: the objective the run is for.
        if (s.first_feasible_rollouts < 0 && s.level + 1 >= opt.levels) {
          s.first_feasible_rollouts = s.rollouts;
          s.first_feasible_seconds = elapsed();
        }
      }
      if (values[i] < s.best) s.best = values[i], s.best_x = x[i], s.best_feasible = out[i].feasible;
      addToElite(values[i], out[i].feasible, x[i]);
    }
    rec.rollouts_per_second += dt > 0 ? simulated / dt : 0;  // summed over calls, see endGeneration
    return values;
  }

  void addToElite(double f, bool feasible, const VecX& x) {
    auto& e = s.elite;
    if (static_cast<int>(e.size()) == SearchSummary::kEliteSize && f >= e.back().f) return;
    for (size_t k = 0; k < e.size(); ++k)
      if ((e[k].x - x).cwiseAbs().maxCoeff() <= 0.02) {
        if (f >= e[k].f) return;  // a better neighbour is already in
        e.erase(e.begin() + k);
        break;
      }
    const auto at = std::upper_bound(e.begin(), e.end(), f, [](double v, const auto& p) { return v < p.f; });
    e.insert(at, SearchSummary::ElitePoint{f, feasible, x});
    if (static_cast<int>(e.size()) > SearchSummary::kEliteSize) e.pop_back();
  }

  // Closes a generation: history, stagnation, progress. `values` are all of the generation's values.
  void endGeneration(GenerationRecord& rec, const std::vector<double>& values, double eval_seconds) {
    rec.generation = ++s.generations;
    rec.rollouts = s.rollouts;
    rec.best = s.best;
    rec.generation_best = values.empty() ? 0 : *std::min_element(values.begin(), values.end());
    rec.generation_median = median(values);
    rec.seconds = elapsed();
    rec.rollouts_per_second = eval_seconds > 0 ? rec.generation_rollouts / eval_seconds : 0;
    s.history.push_back(rec);
    if (!std::isfinite(stall_best) || s.best < stall_best - opt.stagnation_tolerance * std::abs(stall_best))
      stall_best = s.best, stall = 0;
    else ++stall;
    s.wall_seconds = elapsed();
  }

  // The curriculum's next level: the caller's function moves up, the algorithm's points are scored
  // there (one generation, `rec`, when it holds any), and the best and the elite start over. The level
  // stays where it is when the budget cannot pay for that generation: the run stops anyway.
  // Returns whether `rec` was scored.
  bool raiseLevel(solvers::Algorithm& algo, GenerationRecord& rec) {
    const std::vector<VecX> held = algo.held();
    if (!budgetStop().empty() || (!held.empty() && allowed(held.size()) < held.size())) return false;
    s.level_best.push_back(s.best_x);
    ++s.level;
    if (opt.on_level) opt.on_level(s.level);
    s.best = std::numeric_limits<double>::infinity();
    s.best_feasible = false;
    s.elite.clear();
    stall_best = std::numeric_limits<double>::infinity();
    stall = 0;
    rec = GenerationRecord{};
    rec.level = s.level;
    std::vector<double> values;
    if (!held.empty()) {
      const auto t0 = Clock::now();
      values = evaluate(held, rec);
      endGeneration(rec, values, std::chrono::duration<double>(Clock::now() - t0).count());
    }
    algo.rescore(values);
    return !held.empty();
  }

  json save() const {
    json j;
    j["format"] = kFormat;
    j["algorithm"] = opt.algorithm;
    j["seed"] = opt.seed;
    j["dim"] = dim;
    j["population"] = opt.population;
    j["generations"] = s.generations;
    j["rollouts"] = s.rollouts;
    j["evaluations"] = s.evaluations;
    j["diverged"] = s.diverged;
    j["level"] = s.level;
    j["seconds"] = elapsed();
    j["best"] = solvers::jsonNumber(s.best);
    j["best_x"] = solvers::toJson(s.best_x);
    j["best_feasible"] = s.best_feasible;
    j["first_feasible_rollouts"] = s.first_feasible_rollouts;
    j["first_feasible_seconds"] = s.first_feasible_seconds;
    j["stall"] = stall;
    j["stall_best"] = solvers::jsonNumber(stall_best);
    j["history"] = json::array();
    for (const auto& r : s.history) j["history"].push_back(recordToJson(r));
    j["elite"] = json::array();
    for (const auto& e : s.elite) j["elite"].push_back({{"f", e.f}, {"feasible", e.feasible}, {"x", solvers::toJson(e.x)}});
    j["level_best"] = json::array();
    for (const VecX& x : s.level_best) j["level_best"].push_back(solvers::toJson(x));
    return j;
  }

  void load(const json& j) {
    try {
      loadFields(j);
    } catch (const json::exception& e) {
      solvers::unreadableCheckpoint(opt.checkpoint, "", e);
    } catch (const std::invalid_argument& e) {
      solvers::unreadableCheckpoint(opt.checkpoint, "", e);
    }
  }

  void loadFields(const json& j) {
    const auto mismatch = [&](const char* what) {
      throw Error(opt.checkpoint, 0, what, "differs from this run's; start a new run without --resume or use another folder");
    };
    if (j.value("format", "") != kFormat) throw Error(opt.checkpoint, 0, "format", "not a simplan search checkpoint");
    if (j.at("algorithm").get<std::string>() != opt.algorithm) mismatch("algorithm");
    if (j.at("seed").get<unsigned long long>() != opt.seed) mismatch("seed");
    if (j.at("dim").get<int>() != dim) mismatch("dim");
    if (j.at("population").get<int>() != opt.population) mismatch("population");
    s.generations = j.at("generations").get<int>();
    s.rollouts = j.at("rollouts").get<long>();
    s.evaluations = j.value("evaluations", s.rollouts);
    if (j.contains("diverged")) s.diverged = j.at("diverged").get<std::array<long, 2>>();
    s.level = j.value("level", 0);
    if (s.level >= opt.levels) mismatch("level");
    seconds_before = j.at("seconds").get<double>();
    s.best = solvers::numberFromJson(j.at("best"));
    s.best_x = solvers::vecFromJson(j.at("best_x"), dim, "best_x");
    s.best_feasible = j.at("best_feasible").get<bool>();
    s.first_feasible_rollouts = j.at("first_feasible_rollouts").get<long>();
    s.first_feasible_seconds = j.at("first_feasible_seconds").get<double>();
    stall = j.at("stall").get<int>();
    stall_best = solvers::numberFromJson(j.at("stall_best"));
    for (const auto& r : j.at("history")) s.history.push_back(recordFromJson(r));
    for (const auto& e : j.at("elite"))
      s.elite.push_back({e.at("f").get<double>(), e.at("feasible").get<bool>(), solvers::vecFromJson(e.at("x"), dim, "an elite point")});
    if (j.contains("level_best"))
      for (const auto& x : j.at("level_best")) s.level_best.push_back(solvers::vecFromJson(x, dim, "a level's best point"));
    if (static_cast<int>(s.level_best.size()) > s.level) mismatch("level_best");
    s.resumed = true;
  }

  void checkpoint(const json& j) const {
    if (opt.checkpoint.empty()) return;
    writeFileAtomically(opt.checkpoint, j.dump());
  }

  // The checkpoint to resume from, or null when there is none (or resume is off).
  json resumeState() const {
    if (!opt.resume || opt.checkpoint.empty() || !std::filesystem::exists(opt.checkpoint)) return nullptr;
    std::ifstream in(opt.checkpoint);
    try {
      return json::parse(in);
    } catch (const json::exception& e) {
      solvers::unreadableCheckpoint(opt.checkpoint, "", e);
    }
  }
};

SearchSummary runAskTell(Driver& d, std::unique_ptr<solvers::Algorithm> algo) {
  solvers::Random rng(d.opt.seed);
  if (const json j = d.resumeState(); !j.is_null()) {
    d.load(j);
    try {
      rng.load(j.at("rng").get<std::string>());
      algo->load(j.at("state"));
    } catch (const json::exception& e) {
      solvers::unreadableCheckpoint(d.opt.checkpoint, "state", e);
    } catch (const std::invalid_argument& e) {
      solvers::unreadableCheckpoint(d.opt.checkpoint, "state", e);
    }
  }
  if (d.opt.on_level) d.opt.on_level(d.s.level);
  for (;;) {
    if (std::string why = d.budgetStop(); !why.empty()) {
      d.s.stop_reason = why;
      break;
    }
    if (std::string why; algo->converged(why)) {
      d.s.stop_reason = why;
      break;
    }
    std::vector<VecX> x = algo->ask(rng);
    const size_t n = d.allowed(x.size());
    const bool cut = n < x.size();
    x.resize(n);
    GenerationRecord rec;
    rec.level = d.s.level;
    const auto t0 = Clock::now();
    const std::vector<double> values = d.evaluate(x, rec);
    d.endGeneration(rec, values, std::chrono::duration<double>(Clock::now() - t0).count());
    if (cut) {
      // A cut generation is not told: the algorithm's state stays that of a whole generation.
      d.s.stop_reason = "budget (rollouts)";
      if (d.opt.on_generation) d.opt.on_generation(rec, d.s.best_x);
      break;
    }
    algo->tell(x, values, rng);
    const VecX best_x = d.s.best_x;
    GenerationRecord rescored;
    const bool rescore_scored =
        rec.generation_feasible > 0 && d.mayClimb() && d.raiseLevel(*algo, rescored);
    json j = d.save();
    j["rng"] = rng.save();
    j["state"] = algo->save();
    d.checkpoint(j);
    if (d.opt.on_generation) {
      d.opt.on_generation(rec, best_x);
      if (rescore_scored) d.opt.on_generation(rescored, d.s.best_x);
    }
  }
  d.s.wall_seconds = d.elapsed();
  return d.s;
}

// NLopt runs its own loop and asks for one point at a time. Resume replays: NLopt restarts with
// the same seed and is answered from the checkpoint's stored values until it reaches new points,
// which (the algorithms being deterministic given their seed) are exactly where the run stopped.
SearchSummary runNlopt(Driver& d, const std::string& name) {
  const nlopt_algorithm a = nloptAlgorithm(name);
  nlopt::opt o(static_cast<nlopt::algorithm>(a), static_cast<unsigned>(d.dim));
  o.set_lower_bounds(std::vector<double>(d.dim, 0.0));
  o.set_upper_bounds(std::vector<double>(d.dim, 1.0));
  if (d.opt.population > 0) o.set_population(static_cast<unsigned>(d.opt.population));
  const size_t gen_size = d.opt.population > 0 ? d.opt.population : defaultPopulation(d.opt.algorithm);

  std::vector<double> replay;
  if (const json j = d.resumeState(); !j.is_null()) {
    d.load(j);
    try {
      replay = j.at("values").get<std::vector<double>>();
    } catch (const json::exception& e) {
      solvers::unreadableCheckpoint(d.opt.checkpoint, "values", e);
    }
  }
  struct Context {
    explicit Context(Driver& driver) : d(driver) {}
    Driver& d;
    std::vector<double> replay, values;  // values: every value so far, in NLopt's order
    size_t calls = 0, gen_size = 64;
    GenerationRecord rec;
    std::vector<double> gen_values;
    double gen_seconds = 0;
    std::string stop;
    std::exception_ptr error;

    double operator()(const std::vector<double>& xv) {
      const size_t index = calls++;
      if (index < replay.size()) return replay[index];
      if (std::string why = d.budgetStop(); !why.empty()) {
        stop = why;
        throw nlopt::forced_stop();
      }
      const std::vector<VecX> x{Eigen::Map<const VecX>(xv.data(), d.dim)};
      const auto t0 = Clock::now();
      const double v = d.evaluate(x, rec)[0];
      gen_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      values.push_back(v);
      gen_values.push_back(v);
      if (gen_values.size() == gen_size) {
        d.endGeneration(rec, gen_values, gen_seconds);
        json j = d.save();
        j["values"] = values;
        d.checkpoint(j);
        if (d.opt.on_generation) d.opt.on_generation(rec, d.s.best_x);
        rec = GenerationRecord{};
        gen_values.clear();
        gen_seconds = 0;
      }
      return v;
    }
  };
  Context ctx{d};
  ctx.replay = ctx.values = replay;
  ctx.gen_size = gen_size;
  o.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* data) -> double {
        auto& c = *static_cast<Context*>(data);
        try {
          return c(x);
        } catch (const nlopt::forced_stop&) {
          throw;
        } catch (...) {
          // NLopt would turn this into a bare "failure"; keep it to rethrow with its message.
          c.error = std::current_exception();
          throw nlopt::forced_stop();
        }
      },
      &ctx);
  nlopt::srand(d.opt.seed);  // NLopt's generator is its own (per thread); seeded before every run
  std::vector<double> x(d.dim, 0.5);
  double fx = 0;
  try {
    const nlopt::result r = o.optimize(x, fx);
    d.s.stop_reason = std::string("nlopt: ") + nlopt_result_to_string(static_cast<nlopt_result>(r));
  } catch (const nlopt::forced_stop&) {
    if (ctx.error) std::rethrow_exception(ctx.error);
    d.s.stop_reason = ctx.stop.empty() ? "nlopt: forced stop" : ctx.stop;
  } catch (const std::exception& e) {
    if (ctx.error) std::rethrow_exception(ctx.error);
    d.s.stop_reason = std::string("nlopt: ") + e.what();
  }
  if (!ctx.gen_values.empty()) d.endGeneration(ctx.rec, ctx.gen_values, ctx.gen_seconds);
  d.s.wall_seconds = d.elapsed();
  return d.s;
}

}  // namespace

int defaultPopulation(const std::string& algorithm) { return algorithm == "paper-ea" ? 1024 : 64; }

std::string SearchOptions::validate() const {
  if (population < 0) return "population must not be negative";
  if (budget_rollouts < 0) return "budget_rollouts must not be negative";
  if (budget_seconds < 0) return "budget_seconds must not be negative";
  if (stagnation_generations < 0) return "stagnation_generations must not be negative";
  if (resume && checkpoint.empty()) return "resume needs a checkpoint file";
  if (levels < 1) return "levels must be at least 1";
  if (levels > 1 && algorithm.rfind("nlopt:", 0) == 0) return "NLopt cannot score its state again: levels must be 1";
  if (top_level_generations < 0) return "top_level_generations must not be negative";
  if (first_level_hold < 1) return "first_level_hold must be at least 1";
  return "";
}

std::vector<std::string> searchAlgorithms() { return {"paper-ea", "cmaes", "nlopt:NAME"}; }

SearchSummary minimize(int dim, const BatchFunction& f, const SearchOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw Error("", 0, "search", why);
  if (dim < 1) throw Error("", 0, "search", "nothing to search (0 genes)");
  Driver d(options, dim, f);
  if (options.algorithm == "paper-ea") return runAskTell(d, solvers::makePaperEA(dim, options.population, options.initial));
  if (options.algorithm == "cmaes") return runAskTell(d, solvers::makeCmaes(dim, options.population, options.initial));
  if (options.algorithm.rfind("nlopt:", 0) == 0) return runNlopt(d, options.algorithm.substr(6));
  throw Error("", 0, "algorithm", "unknown search algorithm '" + options.algorithm +
                                      "' (expected paper-ea, cmaes or nlopt:NAME)");
}

}  // namespace simplan
