// Per-call cost of the rigid-body algorithms on each bundled robot and on TALOS (when
// ../shared/robots is there). Run: build/bench/bench_dynamics --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true   (medians are what the README quotes)
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include "simplan/dynamics.hpp"
#include "simplan/robot_loader.hpp"

using namespace simplan;

namespace {

struct Fixture {
  Model model;
  std::vector<VecX> q, v, tau;  // a ring of random states, so no call sees a cached answer
};

Fixture makeFixture(Model m) {
  Fixture f{std::move(m), {}, {}, {}};
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 64; ++k) {
    VecX q = f.model.neutral(), v = VecX::Zero(f.model.nv), tau = VecX::Zero(f.model.nv);
    if (f.model.floating_base) {
      Eigen::Quaterniond quat(u(rng), u(rng), u(rng), u(rng));
      quat.normalize();
      q.segment<4>(3) = quat.coeffs();
      q.head<3>() = Vec3(u(rng), u(rng), 1);
    }
    for (const Joint& j : f.model.joints) {
      const double lo = std::isfinite(j.lower) ? j.lower : -3.0, hi = std::isfinite(j.upper) ? j.upper : 3.0;
      q[j.q_index] = lo + (hi - lo) * 0.5 * (1 + u(rng));
    }
    for (int i = 0; i < f.model.nv; ++i) v[i] = 2 * u(rng), tau[i] = 10 * u(rng);
    f.q.push_back(q), f.v.push_back(v), f.tau.push_back(tau);
  }
  return f;
}

template <typename Fn>
void run(benchmark::State& st, const Fixture& f, Fn fn) {
  Data data(f.model);
  size_t k = 0;
  for (auto _ : st) {
    fn(data, k & 63);
    ++k;
  }
  st.counters["nv"] = f.model.nv;
}

void registerRobot(const std::string& label, Model model) {
  auto f = std::make_shared<Fixture>(makeFixture(std::move(model)));
  benchmark::RegisterBenchmark(("aba/" + label).c_str(), [f](benchmark::State& st) {
    run(st, *f, [&](Data& d, size_t k) { benchmark::DoNotOptimize(aba(f->model, d, f->q[k], f->v[k], f->tau[k]).data()); });
  });
  benchmark::RegisterBenchmark(("rnea/" + label).c_str(), [f](benchmark::State& st) {
    run(st, *f, [&](Data& d, size_t k) { benchmark::DoNotOptimize(rnea(f->model, d, f->q[k], f->v[k], f->tau[k]).data()); });
  });
  benchmark::RegisterBenchmark(("crba/" + label).c_str(), [f](benchmark::State& st) {
    run(st, *f, [&](Data& d, size_t k) { benchmark::DoNotOptimize(crba(f->model, d, f->q[k]).data()); });
  });
  benchmark::RegisterBenchmark(("fk_qv/" + label).c_str(), [f](benchmark::State& st) {
    run(st, *f, [&](Data& d, size_t k) {
      forwardKinematics(f->model, d, f->q[k], f->v[k]);
      benchmark::DoNotOptimize(d.vel.back().data());
    });
  });
}

}  // namespace

int main(int argc, char** argv) {
  for (const char* name : {"humanoid32", "biped12", "humanoid33"}) registerRobot(name, loadRobot(name));
  const auto shared = std::filesystem::path(SIMPLAN_SOURCE_DIR) / ".." / "shared" / "robots";
  if (std::filesystem::exists(shared / "talos")) {
    LoadOptions o;
    o.package_paths["talos_data"] = (shared / "talos").string();
    registerRobot("talos_reduced", loadRobot((shared / "talos/urdf/talos_reduced.urdf").string(), o));
  } else {
    std::fprintf(stderr, "note: ../shared/robots absent, TALOS skipped\n");
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
