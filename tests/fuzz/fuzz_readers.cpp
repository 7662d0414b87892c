// libFuzzer targets for every reader of files that come from other people's tools (scripts/fuzz).
// One source, one target per build (SIMPLAN_FUZZ_TARGET names it). Each writes the input to a file,
// as the reader would find it on disk, and reads it. A simplan::Error is the reader doing its job:
// a clear message naming the file. Anything else is a finding: a crash, a sanitizer report, a hang,
// an allocation past -rss_limit_mb, or any other exception (the CLI would print "internal error").
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "config/csv_reader.hpp"
#include "simplan/error.hpp"
#include "simplan/geometry.hpp"
#include "simplan/identify.hpp"
#include "simplan/problem.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/run_folder.hpp"
#include "simplan/search.hpp"

namespace fs = std::filesystem;
using namespace simplan;

namespace {

const fs::path kSource = SIMPLAN_SOURCE_DIR;
const fs::path kHumanoid = kSource / "problems" / "robots" / "humanoid32";

// A scratch folder per process; the humanoid's URDF is linked into it so that a fuzzed overlay or
// log sidecar naming it by a relative path finds it.
const fs::path& scratch() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("simplan_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d);
    for (const char* f : {"humanoid32.urdf", "humanoid32.yaml"})
      if (!fs::exists(d / f)) fs::create_symlink(kHumanoid / f, d / f);
    return d;
  }();
  return dir;
}

fs::path write(const std::string& name, const uint8_t* data, size_t size) {
  const fs::path p = scratch() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

const Model& humanoid() {
  static const Model m = loadRobot((kHumanoid / "humanoid32.yaml").string());
  return m;
}

void readInput(const uint8_t* data, size_t size) {
  const std::string target = SIMPLAN_FUZZ_TARGET;
  if (target == "problem") {
    readProblem(write("problem.yaml", data, size).string(), humanoid());
  } else if (target == "overlay") {
    loadRobot(write("fuzzed_overlay.yaml", data, size).string());
  } else if (target == "urdf") {
    LoadOptions o;
    o.ignore_missing_meshes = true;
    loadRobot(write("fuzzed.urdf", data, size).string(), o);
  } else if (target == "stl") {
    geometry::readMesh(write("mesh.stl", data, size).string());
  } else if (target == "obj") {
    geometry::readMesh(write("mesh.obj", data, size).string());
  } else if (target == "csv") {
    const fs::path p = write("table.csv", data, size);
    const config::CsvText t = config::readCsvText(p.string());
    for (const auto& r : t.rows)
      for (size_t i = 0; i < r.cells.size(); ++i) (void)t.number(r, i, config::CsvText::NonFinite::Allow);
    readCsvTable(p.string());
  } else if (target == "log") {
    // The CSV of a log whose sidecar is a valid one (tests/fuzz/log.yaml); the sidecar itself is
    // YAML, which the identify target covers.
    static const bool sidecar = [] {
      fs::copy_file(kSource / "tests" / "fuzz" / "log.yaml", scratch() / "log.yaml", fs::copy_options::overwrite_existing);
      return true;
    }();
    (void)sidecar;
    readLog(write("log.csv", data, size).string(), humanoid());
  } else if (target == "identify") {
    const std::string p = write("params.yaml", data, size).string();
    VecX x;
    try {
      readIdentifyConfig(p, humanoid());
    } catch (const Error&) {
    }
    try {
      readTrueParameters(p, humanoid(), x);
    } catch (const Error&) {
    }
    readNoise(p);
  } else if (target == "checkpoint") {
    // A run's checkpoint.json (tests/fuzz/checkpoint.json is a real one). The search is set up as the
    // checkpoint says when it says it plainly, so that a mutated checkpoint gets past the checks of
    // algorithm, seed, dimension and population into the loading of its state.
    const fs::path p = write("checkpoint.json", data, size);
    SearchOptions o;
    int dim = 3;
    try {
      const auto j = nlohmann::json::parse(data, data + size);
      dim = std::clamp(j.at("dim").get<int>(), 1, 64);
      o.population = std::clamp(j.at("population").get<int>(), 0, 64);
      o.seed = j.at("seed").get<unsigned long long>();
      const std::string a = j.at("algorithm").get<std::string>();
      if (a == "paper-ea" || a == "cmaes") o.algorithm = a;
      o.budget_rollouts = std::clamp<long>(j.at("rollouts").get<long>(), 0, 1L << 40) + 8;
    } catch (const std::exception&) {
      o.budget_rollouts = 8;
    }
    o.checkpoint = p.string();
    o.resume = true;
    minimize(dim, [](const std::vector<VecX>& x, std::vector<Evaluation>& out) {
      out.assign(x.size(), Evaluation{});
      for (size_t i = 0; i < x.size(); ++i) out[i].f = x[i].squaredNorm();
    }, o);
  } else {
    std::fprintf(stderr, "unknown fuzz target %s\n", target.c_str());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    readInput(data, size);
  } catch (const Error&) {
    // A clear message naming the file: what bad input should get.
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finding: not a simplan::Error: %s\n", e.what());
    std::abort();
  }
  return 0;
}
