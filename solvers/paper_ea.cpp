// paper-ea: the reference's evolutionary search (its Algorithm 1, after NLopt's ISRES by Runarsson
// and Yao, which the reference names as its model).
//
// Generation 0 evaluates `population` uniform random genes. Every later generation sorts them and
//  - gives each of the best 30% but the very best the differential step of ISRES, the "Nelder-Mead
//    like" step x_k + gamma (x_best - x_{k+1}) (gamma = 0.85), kept only when it improves x_k: the
//    elite drifts toward the best along directions the population itself spans;
//  - replaces the other 70% by Gaussian mutants of the elite, each moving its parent by sigma N(0, 1)
//    with per-coordinate step sizes sigma that it then carries. Half of the mutants take sigma from
//    the parent, mutated log-normally as in ISRES (Schwefel's self-adaptation, learning rates
//    tau' = 1/sqrt(2n), tau = 1/sqrt(2 sqrt n); 1/sqrt(n) of the box at the start): step sizes
//    that produce survivors survive with them, which keeps the search from collapsing onto a point
//    that is not a minimum. The other half take the elite's own spread per coordinate times a
//    factor drawn log-uniformly from [1/100, 1]: there are always steps small enough to refine the
//    best, which a feasible region a few percent wide needs. Parents are drawn with a bias toward
//    the best (rank floor(mu u^2) for uniform u): in a penalty landscape most of the elite are poor.
// A run whose best has not improved by 1% for 10 generations has settled in a basin; the search
// then starts again from new uniform random genes (the driver keeps the best point of every run),
// since in the knee problems a fresh start finds a feasible basin sooner than a stuck one leaves
// its own.
#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "simplan/search.hpp"
#include "solvers/algorithm.hpp"

namespace simplan::solvers {

namespace {

constexpr double kEliteFraction = 0.3;
constexpr double kGamma = 0.85;
constexpr double kMinSigma = 1e-9, kMaxSigma = 1.0;
constexpr int kRestartAfter = 10;           // generations without improvement
constexpr double kImprovement = 1e-2;       // relative

class PaperEA final : public Algorithm {
 public:
  PaperEA(int dim, int population, std::vector<VecX> initial)
      : dim_(dim), population_(std::max(population, 4)), initial_(std::move(initial)) {
    elite_ = std::max(2, static_cast<int>(std::lround(kEliteFraction * population_)));
  }

  std::vector<VecX> ask(Random& rng) override {
    std::vector<VecX> out;
    if (pop_.empty()) {
      for (int i = 0; i < population_; ++i) {
        VecX x(dim_);
        for (int d = 0; d < dim_; ++d) x[d] = rng.uniform();
        // Only the run's first population, not a restart's: a restart is meant to leave the basin.
        if (restarts_ == 0 && i < static_cast<int>(initial_.size())) x = initial_[i].cwiseMax(0.0).cwiseMin(1.0);
        out.push_back(x);
      }
      return out;
    }
    for (int k = 1; k < elite_; ++k) {
      VecX y = pop_[k] + kGamma * (pop_[0] - pop_[k + 1]);
      for (int d = 0; d < dim_; ++d) y[d] = reflectIntoUnit(y[d]);
      out.push_back(y);
    }
    const double tau_global = 1 / std::sqrt(2.0 * dim_), tau_local = 1 / std::sqrt(2 * std::sqrt(double(dim_)));
    VecX mean = VecX::Zero(dim_), var = VecX::Zero(dim_);
    for (int k = 0; k < elite_; ++k) mean += pop_[k];
    mean /= elite_;
    for (int k = 0; k < elite_; ++k) var += (pop_[k] - mean).cwiseAbs2();
    const VecX spread = (var / (elite_ - 1)).cwiseSqrt();
    asked_sigma_.clear();
    for (int k = 1; k < elite_; ++k) asked_sigma_.push_back(sigma_[k]);
    for (int i = 0; i < population_ - elite_; ++i) {
      const double u = rng.uniform();
      const int parent = std::min(elite_ - 1, static_cast<int>(elite_ * u * u));
      VecX sigma(dim_), y(dim_);
      if (i % 2 == 0) {
        const double global = tau_global * rng.normal();
        for (int d = 0; d < dim_; ++d) sigma[d] = sigma_[parent][d] * std::exp(global + tau_local * rng.normal());
      } else {
        sigma = spread * std::pow(10.0, -2.0 * rng.uniform());
      }
      for (int d = 0; d < dim_; ++d) {
        sigma[d] = std::clamp(sigma[d], kMinSigma, kMaxSigma);
        y[d] = reflectIntoUnit(pop_[parent][d] + sigma[d] * rng.normal());
      }
      asked_sigma_.push_back(sigma);
      out.push_back(y);
    }
    return out;
  }

  void tell(const std::vector<VecX>& x, const std::vector<double>& f, Random&) override {
    if (pop_.empty()) {
      pop_ = x;
      f_ = f;
      sigma_.assign(x.size(), VecX::Constant(dim_, 1 / std::sqrt(double(dim_))));
    } else {
      for (int k = 1; k < elite_; ++k)
        if (f[k - 1] < f_[k]) pop_[k] = x[k - 1], f_[k] = f[k - 1];
      for (int i = 0; i < population_ - elite_; ++i) {
        pop_[elite_ + i] = x[elite_ - 1 + i];
        f_[elite_ + i] = f[elite_ - 1 + i];
        sigma_[elite_ + i] = asked_sigma_[elite_ - 1 + i];
      }
    }
    sortPopulation();
    if (!std::isfinite(run_best_) || f_[0] < run_best_ - kImprovement * std::abs(run_best_)) {
      run_best_ = f_[0];
      stall_ = 0;
    } else if (++stall_ >= kRestartAfter) {
      pop_.clear();  // the next ask() draws a new uniform population
      f_.clear();
      sigma_.clear();
      run_best_ = std::numeric_limits<double>::infinity();
      stall_ = 0;
      ++restarts_;
    }
  }

  std::vector<VecX> held() const override { return pop_; }

  void rescore(const std::vector<double>& f) override {
    if (f.size() != pop_.size()) throw std::logic_error("paper-ea: rescore needs one value per held point");
    f_ = f;
    sortPopulation();
    run_best_ = f_.empty() ? std::numeric_limits<double>::infinity() : f_[0];
    stall_ = 0;
  }

  nlohmann::json save() const override {
    nlohmann::json j;
    j["population"] = population_;
    j["x"] = nlohmann::json::array();
    for (const VecX& x : pop_) j["x"].push_back(toJson(x));
    j["f"] = f_;
    j["run_best"] = jsonNumber(run_best_);
    j["stall"] = stall_;
    j["restarts"] = restarts_;
    j["sigma"] = nlohmann::json::array();
    for (const VecX& x : sigma_) j["sigma"].push_back(toJson(x));
    return j;
  }

  void load(const nlohmann::json& j) override {
    pop_.clear();
    for (const auto& x : j.at("x")) pop_.push_back(vecFromJson(x, dim_, "a point"));
    f_ = j.at("f").get<std::vector<double>>();
    sigma_.clear();
    for (const auto& x : j.at("sigma")) sigma_.push_back(vecFromJson(x, dim_, "a step size"));
    // ask() reads population_ points, values and step sizes (or none, before the first tell()).
    const size_t n = pop_.empty() ? 0 : static_cast<size_t>(population_);
    if (pop_.size() != n || f_.size() != n || sigma_.size() != n)
      throw std::invalid_argument("the population holds " + std::to_string(pop_.size()) + " points, " +
                                  std::to_string(f_.size()) + " values and " + std::to_string(sigma_.size()) +
                                  " step sizes, not " + std::to_string(population_) + " of each");
    run_best_ = numberFromJson(j.at("run_best"));
    stall_ = j.at("stall").get<int>();
    restarts_ = j.at("restarts").get<int>();
  }

 private:
  // Best first; ties keep their order, so the ranking is a function of the values alone.
  void sortPopulation() {
    std::vector<int> order(pop_.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return f_[a] < f_[b]; });
    std::vector<VecX> pop(pop_.size()), sigma(pop_.size());
    std::vector<double> f(pop_.size());
    for (size_t i = 0; i < order.size(); ++i) pop[i] = pop_[order[i]], f[i] = f_[order[i]], sigma[i] = sigma_[order[i]];
    pop_.swap(pop);
    f_.swap(f);
    sigma_.swap(sigma);
  }

  int dim_, population_, elite_;
  std::vector<VecX> initial_;
  std::vector<VecX> pop_, sigma_;  // sorted best first, with each gene's step sizes
  std::vector<double> f_;
  std::vector<VecX> asked_sigma_;  // step sizes of the points last asked
  double run_best_ = std::numeric_limits<double>::infinity();
  int stall_ = 0, restarts_ = 0;
};

}  // namespace

std::unique_ptr<Algorithm> makePaperEA(int dim, int population, std::vector<VecX> initial) {
  return std::make_unique<PaperEA>(dim, population > 0 ? population : defaultPopulation("paper-ea"), std::move(initial));
}

}  // namespace simplan::solvers
