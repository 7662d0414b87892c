#include "simplan/recording.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "simplan/error.hpp"

namespace simplan {

namespace {
const char* kAxes[] = {"x", "y", "z"};
const char* kWrench[] = {"fx", "fy", "fz", "mx", "my", "mz"};
}  // namespace

Recording::Recording(const Model& model) : model_(model) { cols_ = header().size(); }

std::vector<std::string> Recording::header() const {
  std::vector<std::string> h{"time"};
  for (const char* prefix : {"qd_", "q_", "qdot_", "tau_"})
    for (const Joint& j : model_.joints) h.push_back(prefix + j.name);
  for (const char* a : kAxes) h.push_back(std::string("root_") + a);
  for (const char* a : kAxes) h.push_back(std::string("root_r") + a);
  for (const char* side : {"lfoot_", "rfoot_"})
    for (const char* w : kWrench) h.push_back(std::string(side) + w);
  for (const char* c : {"touching", "sticking", "sliding", "env_collisions", "self_collisions", "clamped"})
    h.push_back(c);
  return h;
}

void Recording::add(double time, const VecX& q_desired, const VecX& q, const VecX& v, const Sensors& s) {
  data_.push_back(time);
  for (int j = 0; j < model_.nj(); ++j) data_.push_back(q_desired[j]);
  for (const Joint& j : model_.joints) data_.push_back(q[j.q_index]);
  for (const Joint& j : model_.joints) data_.push_back(v[j.v_index]);
  for (const Joint& j : model_.joints) data_.push_back(s.tau[j.v_index]);
  for (int i = 0; i < 3; ++i) data_.push_back(s.root_position[i]);
  for (int i = 0; i < 3; ++i) data_.push_back(s.root_rotation[i]);
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < 6; ++i) data_.push_back(s.foot_wrench[side][i]);
  for (int c : {s.touching, s.sticking, s.sliding, s.env_collisions, s.self_collisions, s.clamped})
    data_.push_back(c);
  ++rows_;
}

RecordingCost recordingCost(const Model& model, long rows) {
  const double values = double(Recording(model).header().size()) * double(std::max(0L, rows));
  constexpr double kTextPerValue = 25;  // up to 24 characters and a comma
  constexpr double kGrowth = 2;       // the vector of values doubles as it grows
  return {values * (kGrowth * sizeof(double) + kTextPerValue), values * kTextPerValue};
}

void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error(path, 0, "", "cannot write file");
    out << text;
    out.flush();
    if (!out) throw Error(path, 0, "", "write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(path, 0, "", "cannot rename " + tmp + ": " + ec.message());
}

void Recording::write(const std::string& path) const {
  std::string text;
  const auto h = header();
  for (size_t i = 0; i < h.size(); ++i) text += (i ? "," : "") + h[i];
  text += "\n";
  char buf[32];
  for (size_t r = 0; r < rows_; ++r) {
    for (size_t c = 0; c < cols_; ++c) {
      // Shortest text that reads back to the same double.
      const auto res = std::to_chars(buf, buf + sizeof buf, data_[r * cols_ + c]);
      if (c) text += ',';
      text.append(buf, res.ptr);
    }
    text += '\n';
  }
  writeFileAtomically(path, text);
}

}  // namespace simplan
