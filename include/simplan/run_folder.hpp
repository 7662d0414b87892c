#pragma once
// Reading back what simplan writes (docs/formats.md): numeric CSV tables (trajectory.csv,
// best_trajectory.csv, history.csv) and where a planning run's files are. Used by the exporters
// (simplan export, simplan render), which must take a run folder from any cwd and must turn a
// missing or malformed file into an Error naming it, never into a crash.
#include <string>
#include <vector>

#include "simplan/model.hpp"

namespace simplan {

// A CSV of one header line and rows of finite numbers (or "nan"/"inf", which simplan never writes
// but a hand-edited file might: they are kept, not rejected).
struct CsvTable {
  std::string path;
  std::vector<std::string> columns;
  std::vector<double> data;  // row-major, rows() x columns.size()
  size_t rows() const { return columns.empty() ? 0 : data.size() / columns.size(); }
  int column(const std::string& name) const;  // -1 when absent
  double at(size_t row, int col) const { return data[row * columns.size() + static_cast<size_t>(col)]; }
  // The column's values; throws Error naming the file when the column is absent.
  std::vector<double> values(const std::string& name) const;
};

// Throws Error(path, row, column, ...) on a missing file, an empty file, a cell that is not a
// number, or a row with too few or too many cells.
CsvTable readCsvTable(const std::string& path);

// The problem file a run was planned for: `override_path` when given, else result.json's "problem"
// as written (relative to the cwd of the run), tried against the cwd, then the run folder and its
// parents, then the source tree (bundled problems). Throws Error naming result.json when none exists.
std::string runProblemPath(const std::string& run_dir, const std::string& override_path = "");

// The configuration (nq) of row `row` of a trajectory table: joint values from q_<joint>, and for a
// floating base the root from root_x..root_rz (rotation vector). Columns are looked up once.
class TrajectoryPoses {
 public:
  // Throws Error naming the file when a q_<joint> or root column of the model is missing.
  TrajectoryPoses(const Model& model, const CsvTable& table);
  VecX configuration(size_t row) const;
  double time(size_t row) const { return table_.at(row, time_col_); }
  size_t rows() const { return table_.rows(); }

 private:
  const Model& model_;
  const CsvTable& table_;
  int time_col_ = -1;
  std::vector<int> joint_col_;  // (nj)
  int root_col_[6] = {-1, -1, -1, -1, -1, -1};
};

// A rotation matrix to roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll)), the attitude angles the
// reference's Fig. 6 and 10 plot.
Vec3 rollPitchYaw(const Mat3& R);

}  // namespace simplan
