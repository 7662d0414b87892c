#include "simplan/run_folder.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "config/csv_reader.hpp"
#include "simplan/error.hpp"

namespace simplan {

namespace fs = std::filesystem;

int CsvTable::column(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

std::vector<double> CsvTable::values(const std::string& name) const {
  const int c = column(name);
  if (c < 0) throw Error(path, 1, name, "no such column");
  std::vector<double> v(rows());
  for (size_t r = 0; r < rows(); ++r) v[r] = at(r, c);
  return v;
}

CsvTable readCsvTable(const std::string& path) {
  const config::CsvText text = config::readCsvText(path);
  CsvTable t;
  t.path = path;
  t.columns = text.columns;
  t.data.reserve(text.rows.size() * text.columns.size());
  for (const auto& r : text.rows)
    for (size_t i = 0; i < r.cells.size(); ++i) t.data.push_back(text.number(r, i, config::CsvText::NonFinite::Allow));
  return t;
}

std::string runProblemPath(const std::string& run_dir, const std::string& override_path) {
  if (!override_path.empty()) {
    if (!fs::exists(override_path)) throw Error(override_path, 0, "", "no such problem file");
    return override_path;
  }
  const std::string result = (fs::path(run_dir) / "result.json").string();
  std::ifstream in(result);
  if (!in) throw Error(result, 0, "", "cannot open file (is this a planning run's folder?)");
  std::string problem;
  try {
    problem = nlohmann::json::parse(in).at("problem").get<std::string>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(result, 0, "problem", std::string("not a planning result: ") + e.what());
  }
  const fs::path p(problem);
  if (p.is_absolute() || fs::exists(p)) {
    if (!fs::exists(p)) throw Error(result, 0, "problem", "names " + problem + ", which does not exist (pass --problem)");
    return problem;
  }
  // A relative name was relative to where `plan` ran: look from the run folder upwards, then in the
  // source tree, which holds the bundled problems.
  std::error_code ec;
  for (fs::path dir = fs::absolute(run_dir, ec); !dir.empty(); dir = dir.parent_path()) {
    if (fs::exists(dir / p)) return (dir / p).string();
    if (dir == dir.parent_path()) break;
  }
#ifdef SIMPLAN_SOURCE_DIR
  if (fs::exists(fs::path(SIMPLAN_SOURCE_DIR) / p)) return (fs::path(SIMPLAN_SOURCE_DIR) / p).string();
#endif
  throw Error(result, 0, "problem", "names " + problem + ", not found from here or the run folder (pass --problem)");
}

TrajectoryPoses::TrajectoryPoses(const Model& model, const CsvTable& table) : model_(model), table_(table) {
  time_col_ = table.column("time");
  if (time_col_ < 0) throw Error(table.path, 1, "time", "no such column (not a trajectory CSV)");
  for (const Joint& j : model.joints) {
    const int c = table.column("q_" + j.name);
    if (c < 0) throw Error(table.path, 1, "q_" + j.name, "no such column: the trajectory is not of robot " + model.name);
    joint_col_.push_back(c);
  }
  if (model.floating_base) {
    const char* names[6] = {"root_x", "root_y", "root_z", "root_rx", "root_ry", "root_rz"};
    for (int k = 0; k < 6; ++k) {
      root_col_[k] = table.column(names[k]);
      if (root_col_[k] < 0) throw Error(table.path, 1, names[k], "no such column");
    }
  }
}

VecX TrajectoryPoses::configuration(size_t row) const {
  VecX q = model_.neutral();
  for (int j = 0; j < model_.nj(); ++j) q[model_.joints[j].q_index] = table_.at(row, joint_col_[j]);
  if (model_.floating_base) {
    for (int k = 0; k < 3; ++k) q[k] = table_.at(row, root_col_[k]);
    const Vec3 r(table_.at(row, root_col_[3]), table_.at(row, root_col_[4]), table_.at(row, root_col_[5]));
    const Eigen::Quaterniond quat(rotationFromVector(r));
    q[3] = quat.x();
    q[4] = quat.y();
    q[5] = quat.z();
    q[6] = quat.w();
  }
  return q;
}

Vec3 rollPitchYaw(const Mat3& R) {
  // Clamped: rounding can push |R(2,0)| a hair past 1 at pitch +-90 degrees.
  const double s = std::max(-1.0, std::min(1.0, -R(2, 0)));
  return Vec3(std::atan2(R(2, 1), R(2, 2)), std::asin(s), std::atan2(R(1, 0), R(0, 0)));
}

}  // namespace simplan
