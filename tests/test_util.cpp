#include "test_util.hpp"

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "simplan/error.hpp"

namespace simplan::test {

namespace {

// ctest runs every test in a process of its own, and every test's files live under a name with that
// process's id (TMP/simplan_<what>_<pid>...): this removes them when the process's tests pass, and
// keeps them, saying where, when one failed.
class TempFilesCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    namespace fs = std::filesystem;
    const std::string pid = std::to_string(::getpid());
    std::error_code ec;
    const bool failed = ::testing::UnitTest::GetInstance()->Failed();
    for (const auto& e : fs::directory_iterator(fs::temp_directory_path(), ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("simplan_", 0) != 0) continue;
      const size_t at = name.find("_" + pid);
      if (at == std::string::npos) continue;
      const size_t end = at + 1 + pid.size();
      if (end < name.size() && name[end] != '_' && name[end] != '.') continue;  // another pid's prefix
      if (failed)
        std::fprintf(stderr, "test files kept for inspection: %s\n", e.path().c_str());
      else
        fs::remove_all(e.path(), ec);
    }
  }
};

[[maybe_unused]] ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempFilesCleanup);

}  // namespace

std::string sharedRobotsDir() {
  const auto p = std::filesystem::path(SIMPLAN_SOURCE_DIR) / ".." / "shared" / "robots";
  return std::filesystem::is_directory(p) ? p.lexically_normal().string() : "";
}

std::vector<std::string> bundledRobots() { return {"humanoid32", "biped12", "humanoid33"}; }

State randomState(const Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s.q = model.neutral();
  s.v = VecX::Zero(model.nv);
  s.tau = VecX::Zero(model.nv);
  if (model.floating_base) {
    s.q.head<3>() = Vec3(u(rng), u(rng), 1.0 + u(rng));
    Eigen::Quaterniond quat(u(rng), u(rng), u(rng), u(rng));
    quat.normalize();
    s.q.segment<4>(3) = quat.coeffs();
    for (int i = 0; i < 6; ++i) s.v[i] = 2.0 * u(rng);
    for (int i = 0; i < 6; ++i) s.tau[i] = 20.0 * u(rng);
  }
  for (const Joint& jt : model.joints) {
    const double lo = std::isfinite(jt.lower) ? jt.lower : -M_PI;
    const double hi = std::isfinite(jt.upper) ? jt.upper : M_PI;
    s.q[jt.q_index] = lo + (hi - lo) * 0.5 * (1.0 + u(rng));
    s.v[jt.v_index] = 3.0 * u(rng);
    s.tau[jt.v_index] = 10.0 * u(rng);
  }
  return s;
}

CommandResult run(const std::string& command) {
  CommandResult r{-1, ""};
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

double maxRelativeError(const VecX& a, const VecX& b, double floor) {
  double e = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    e = std::max(e, std::abs(a[i] - b[i]) / std::max(std::abs(b[i]), floor));
  return e;
}

std::filesystem::path freshTempDir(const std::string& suite, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("simplan_" + suite + "_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int runAndKillAfterGenerations(const std::vector<std::string>& argv, const std::filesystem::path& out_dir,
                               int generations) {
  const pid_t pid = fork();
  if (pid < 0) return 0;
  if (pid == 0) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  int seen = 0;
  for (int i = 0; i < 3000 && seen < generations; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::ifstream in(out_dir / "checkpoint.json");
    if (!in) continue;
    try {
      seen = nlohmann::json::parse(in).at("generations").get<int>();
    } catch (...) {
      // A checkpoint is renamed into place whole; a parse error is one still being read elsewhere.
    }
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  return seen;
}

ResumedRun planWholeAndKilledThenResumed(const std::string& problem, const std::filesystem::path& dir,
                                         const std::vector<std::string>& args) {
  namespace fs = std::filesystem;
  const std::string bin = SIMPLAN_BINARY;
  std::string joined;
  for (const std::string& a : args) joined += " " + a;
  ResumedRun out;
  auto r = run(bin + " plan " + problem + " --out " + (dir / "whole").string() + joined);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const fs::path killed = dir / "killed";
  std::vector<std::string> argv = {bin, "plan", problem, "--out", killed.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  const int generations = runAndKillAfterGenerations(argv, killed, 3);
  EXPECT_GE(generations, 3) << "no checkpoint appeared";
  EXPECT_FALSE(fs::exists(killed / "result.json")) << "the run finished before it was killed; make it longer";
  r = run(bin + " plan " + problem + " --out " + killed.string() + joined + " --resume");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::ifstream a(dir / "whole" / "result.json"), b(killed / "result.json");
  if (a) out.whole = nlohmann::json::parse(a);
  if (b) out.resumed = nlohmann::json::parse(b);
  return out;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const simplan::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace simplan::test
