// cmaes: CMA-ES as in Hansen's tutorial ("The CMA Evolution Strategy: A Tutorial", 2016), with
// IPOP restarts (Auger and Hansen 2005): whenever a run stalls the population doubles and the search
// starts again from a new random mean. Bounds by repair: a sample outside [0, 1]^n is clamped and the
// clamped point both evaluated and used in the update, so the distribution learns only from points
// that were really tried.
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "simplan/search.hpp"
#include "solvers/algorithm.hpp"

namespace simplan::solvers {

namespace {

constexpr double kInitialSigma = 0.3;  // of the unit box

class Cmaes final : public Algorithm {
 public:
  Cmaes(int dim, int population, std::vector<VecX> initial)
      : n_(dim), lambda0_(population),
        m0_(initial.empty() ? VecX::Constant(dim, 0.5) : VecX(initial[0].cwiseMax(0.0).cwiseMin(1.0))) {}

  std::vector<VecX> ask(Random& rng) override {
    if (lambda_ == 0) start(rng, lambda0_, m0_);
    std::vector<VecX> out;
    for (int k = 0; k < lambda_; ++k) {
      VecX z(n_);
      for (int d = 0; d < n_; ++d) z[d] = rng.normal();
      out.push_back((m_ + sigma_ * (B_ * (D_.asDiagonal() * z))).cwiseMax(0.0).cwiseMin(1.0));
    }
    return out;
  }

  void tell(const std::vector<VecX>& x, const std::vector<double>& f, Random& rng) override {
    const int lambda = lambda_, mu = lambda / 2;
    std::vector<int> order(lambda);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return f[a] < f[b]; });

    VecX w(mu);
    for (int i = 0; i < mu; ++i) w[i] = std::log(mu + 0.5) - std::log(i + 1.0);
    w /= w.sum();
    const double mueff = 1.0 / w.squaredNorm();
    const double n = n_;
    const double cs = (mueff + 2) / (n + mueff + 5);
    const double ds = 1 + 2 * std::max(0.0, std::sqrt((mueff - 1) / (n + 1)) - 1) + cs;
    const double cc = (4 + mueff / n) / (n + 4 + 2 * mueff / n);
    const double c1 = 2 / ((n + 1.3) * (n + 1.3) + mueff);
    const double cmu = std::min(1 - c1, 2 * (mueff - 2 + 1 / mueff) / ((n + 2) * (n + 2) + mueff));
    const double chiN = std::sqrt(n) * (1 - 1 / (4 * n) + 1 / (21 * n * n));

    std::vector<VecX> y(mu);
    VecX yw = VecX::Zero(n_);
    for (int i = 0; i < mu; ++i) {
      y[i] = (x[order[i]] - m_) / sigma_;
      yw += w[i] * y[i];
    }
    m_ += sigma_ * yw;
    const VecX invsqrtC_yw = B_ * (B_.transpose() * yw).cwiseQuotient(D_);
    ps_ = (1 - cs) * ps_ + std::sqrt(cs * (2 - cs) * mueff) * invsqrtC_yw;
    ++g_;
    const double hs_norm = ps_.norm() / std::sqrt(1 - std::pow(1 - cs, 2.0 * g_));
    const double hs = hs_norm < (1.4 + 2 / (n + 1)) * chiN ? 1 : 0;
    pc_ = (1 - cc) * pc_ + hs * std::sqrt(cc * (2 - cc) * mueff) * yw;
    MatX rank_mu = MatX::Zero(n_, n_);
    for (int i = 0; i < mu; ++i) rank_mu += w[i] * y[i] * y[i].transpose();
    C_ = (1 - c1 - cmu) * C_ + c1 * (pc_ * pc_.transpose() + (1 - hs) * cc * (2 - cc) * C_) + cmu * rank_mu;
    sigma_ *= std::exp(cs / ds * (ps_.norm() / chiN - 1));
    decompose();

    // Stall tests of the current run (the tutorial's TolX, TolFun, NoEffectAxis family, simplified).
    const double gen_best = f[order[0]], gen_worst = f[order[lambda - 1]];
    if (!std::isfinite(run_best_) || gen_best < run_best_ - 1e-12 * std::abs(run_best_)) run_best_ = gen_best, stall_ = 0;
    else ++stall_;
    const int stall_limit = 10 + static_cast<int>(std::ceil(30.0 * n / lambda));
    const double cond = D_.maxCoeff() / D_.minCoeff();
    if (stall_ > stall_limit || sigma_ * D_.maxCoeff() < 1e-9 || cond > 1e7 ||
        gen_worst - gen_best <= 1e-12 * std::max(1.0, std::abs(gen_best))) {
      ++restarts_;
      VecX m0(n_);
      for (int d = 0; d < n_; ++d) m0[d] = rng.uniform();
      start(rng, 2 * lambda_, m0);
    }
  }

  void rescore(const std::vector<double>&) override {
    run_best_ = std::numeric_limits<double>::infinity();
    stall_ = 0;
  }

  nlohmann::json save() const override {
    nlohmann::json j;
    j["lambda"] = lambda_;
    j["g"] = g_;
    j["sigma"] = sigma_;
    j["m"] = toJson(m_);
    j["pc"] = toJson(pc_);
    j["ps"] = toJson(ps_);
    j["C"] = toJson(Eigen::Map<const VecX>(C_.data(), C_.size()));
    j["run_best"] = jsonNumber(run_best_);
    j["stall"] = stall_;
    j["restarts"] = restarts_;
    return j;
  }

  void load(const nlohmann::json& j) override {
    lambda_ = j.at("lambda").get<int>();
    if (lambda_ < 2 || lambda_ > (1 << 20)) throw std::invalid_argument("lambda " + std::to_string(lambda_) + " is out of range");
    g_ = j.at("g").get<int>();
    sigma_ = j.at("sigma").get<double>();
    m_ = vecFromJson(j.at("m"), n_, "the mean");
    pc_ = vecFromJson(j.at("pc"), n_, "the evolution path pc");
    ps_ = vecFromJson(j.at("ps"), n_, "the evolution path ps");
    const VecX c = vecFromJson(j.at("C"), Eigen::Index(n_) * n_, "the covariance");
    C_ = Eigen::Map<const MatX>(c.data(), n_, n_);
    run_best_ = numberFromJson(j.at("run_best"));
    stall_ = j.at("stall").get<int>();
    restarts_ = j.at("restarts").get<int>();
    decompose();
  }

 private:
  void start(Random&, int lambda, const VecX& mean) {
    lambda_ = std::max(lambda, 4 + static_cast<int>(3 * std::log(double(n_))));
    m_ = mean;
    sigma_ = kInitialSigma;
    C_ = MatX::Identity(n_, n_);
    pc_ = ps_ = VecX::Zero(n_);
    g_ = 0;
    run_best_ = std::numeric_limits<double>::infinity();
    stall_ = 0;
    decompose();
  }

  void decompose() {
    // Evaluated into a temporary: in place, C_(i, j) would read a C_(j, i) already overwritten (Eigen's
    // transpose aliasing), leaving C_ slightly asymmetric, and a resumed run, which symmetrizes the
    // saved C_ once more, would leave the uninterrupted run's path.
    const MatX symmetric = 0.5 * (C_ + C_.transpose());
    C_ = symmetric;
    Eigen::SelfAdjointEigenSolver<MatX> es(C_);
    B_ = es.eigenvectors();
    D_ = es.eigenvalues().cwiseMax(1e-300).cwiseSqrt();
  }

  int n_, lambda0_, lambda_ = 0, g_ = 0, stall_ = 0, restarts_ = 0;
  VecX m0_;  // the first start's mean
  double sigma_ = kInitialSigma, run_best_ = 0;
  VecX m_, pc_, ps_, D_;
  MatX C_, B_;
};

}  // namespace

std::unique_ptr<Algorithm> makeCmaes(int dim, int population, std::vector<VecX> initial) {
  return std::make_unique<Cmaes>(dim, population > 0 ? population : defaultPopulation("cmaes"), std::move(initial));
}

}  // namespace simplan::solvers
