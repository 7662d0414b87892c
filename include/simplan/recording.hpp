#pragma once
// The trajectory CSV that simplan writes for every simulated motion (format: docs/formats.md).
#include <string>
#include <vector>

#include "simplan/simulator.hpp"

namespace simplan {

class Recording {
 public:
  explicit Recording(const Model& model);

  // Appends the state at the start of the step that d.sensors describe, with its targets q_desired.
  // Call right after step(): time is d.time - dt, q and v those before the step.
  void add(double time, const VecX& q_desired, const VecX& q, const VecX& v, const Sensors& s);

  size_t rows() const { return rows_; }
  std::vector<std::string> header() const;

  // Writes path atomically (a temporary beside it, then rename): a killed run leaves the old file.
  void write(const std::string& path) const;

 private:
  const Model& model_;
  std::vector<double> data_;
  size_t rows_ = 0, cols_ = 0;
};

// Upper bounds of what a recording of `rows` rows of `model` costs: in memory its values and, while
// write() runs, their text; on disk the file (the shortest text that reads back to a double has at
// most 24 characters, plus its comma).
struct RecordingCost {
  double memory_bytes = 0, disk_bytes = 0;
};
RecordingCost recordingCost(const Model& model, long rows);

// Writes `text` to `path` through a temporary file and a rename.
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace simplan
