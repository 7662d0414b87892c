#pragma once
// The ask/tell interface behind the population-based algorithms of minimize() (search.hpp). The
// driver (solvers/search.cpp) owns budgets, the best point, history and checkpoints; an algorithm
// only proposes points and learns from their values, and saves and restores its full state so that
// a resumed run continues exactly.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "simplan/spatial.hpp"

namespace simplan::solvers {

// The one source of randomness of a search: a 64-bit Mersenne Twister with our own uniform and
// normal draws, so that a seed gives the same numbers with any standard library.
class Random {
 public:
  explicit Random(unsigned long long seed = 1) : gen_(seed) {}
  double uniform() { return double(gen_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {                                               // Box-Muller, no cached value
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  int below(int n) { return static_cast<int>(uniform() * n); }
  std::string save() const {
    std::ostringstream s;
    s << gen_;
    return s.str();
  }
  void load(const std::string& state) {
    std::istringstream s(state);
    s >> gen_;
  }

 private:
  std::mt19937_64 gen_;
};

nlohmann::json toJson(const VecX& v);
VecX vecFromJson(const nlohmann::json& j);
// The same, for a vector that must have n values: a checkpoint's state is checked before it is used,
// since a wrong size would be read past its end (std::invalid_argument, "unreadable checkpoint").
VecX vecFromJson(const nlohmann::json& j, Eigen::Index n, const char* what);
// JSON has no infinity: +inf (an unset best) is stored as null.
nlohmann::json jsonNumber(double x);
double numberFromJson(const nlohmann::json& j);
// Folds x back into [0, 1] by reflection at the faces (a step past a bound lands inside).
double reflectIntoUnit(double x);

class Algorithm {
 public:
  virtual ~Algorithm() = default;
  // The next points to evaluate (never empty unless converged() is true).
  virtual std::vector<VecX> ask(Random& rng) = 0;
  // Their values, in the order asked.
  virtual void tell(const std::vector<VecX>& x, const std::vector<double>& f, Random& rng) = 0;
  // True when the algorithm cannot make progress any more (it then names why).
  virtual bool converged(std::string& why) const {
    (void)why;
    return false;
  }
  // The points it keeps with their values (paper-ea: its population), to be scored again when the
  // objective changes (a curriculum's next level); rescore() gets their new values in that order.
  // An algorithm that keeps no values (CMA-ES) holds none and only forgets its stall history.
  virtual std::vector<VecX> held() const { return {}; }
  virtual void rescore(const std::vector<double>& f) { (void)f; }
  virtual nlohmann::json save() const = 0;
  virtual void load(const nlohmann::json& state) = 0;
};

// `initial`: points of the very first generation (paper-ea: they replace its first random genes;
// CMA-ES: the first one is its first mean).
std::unique_ptr<Algorithm> makePaperEA(int dim, int population, std::vector<VecX> initial = {});
std::unique_ptr<Algorithm> makeCmaes(int dim, int population, std::vector<VecX> initial = {});

}  // namespace simplan::solvers
