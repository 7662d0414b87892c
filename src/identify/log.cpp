// The experiment log: a CSV of commanded targets and sensor readings with a YAML sidecar
// (docs/formats.md, "Experiment log").
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "config/csv_reader.hpp"
#include "config/environment.hpp"
#include "config/yaml_reader.hpp"
#include "simplan/error.hpp"
#include "simplan/identify.hpp"
#include "simplan/recording.hpp"

namespace simplan {

namespace fs = std::filesystem;
using config::YamlReader;

namespace {

const char* kImuAtt[] = {"imu_rx", "imu_ry", "imu_rz"};
const char* kImuGyro[] = {"imu_wx", "imu_wy", "imu_wz"};
const char* kWrench[] = {"fx", "fy", "fz", "mx", "my", "mz"};
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Column groups a sidecar lists under `signals`.
const char* kGroups[] = {"q", "imu_attitude", "imu_gyro", "left_foot", "right_foot"};

int groupOfChannel(const Model& m, int c) {
  if (c < m.nj()) return 0;
  if (c < Channels::gyro(m)) return 1;
  if (c < Channels::foot(m, 0)) return 2;
  if (c < Channels::foot(m, 1)) return 3;
  return 4;
}

std::string num(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string vec(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

using config::toVec3;

Environment readEnvironment(const YamlReader& r, const YAML::Node& n) {
  Environment env;
  config::readEnvironment(r, n, env);
  return env;
}

}  // namespace

const char* signalName(Signal s) {
  switch (s) {
    case Signal::JointAngle: return "q";
    case Signal::ImuAttitude: return "imu_attitude";
    case Signal::ImuGyro: return "imu_gyro";
    case Signal::FootForce: return "foot_force";
    case Signal::FootMoment: return "foot_moment";
  }
  return "?";
}

std::vector<std::string> Channels::names(const Model& m) {
  std::vector<std::string> h;
  for (const Joint& j : m.joints) h.push_back("q_" + j.name);
  for (const char* a : kImuAtt) h.push_back(a);
  for (const char* a : kImuGyro) h.push_back(a);
  for (const char* side : {"lfoot_", "rfoot_"})
    for (const char* w : kWrench) h.push_back(std::string(side) + w);
  return h;
}

Signal Channels::signalOf(const Model& m, int c) {
  if (c < m.nj()) return Signal::JointAngle;
  if (c < gyro(m)) return Signal::ImuAttitude;
  if (c < foot(m, 0)) return Signal::ImuGyro;
  return (c - foot(m, 0)) % 6 < 3 ? Signal::FootForce : Signal::FootMoment;
}

std::string sidecarPathOf(const std::string& p) {
  fs::path path(p);
  if (path.extension() == ".yaml") return p;
  return path.replace_extension(".yaml").string();
}

std::string csvPathOf(const std::string& p) {
  fs::path path(p);
  if (path.extension() == ".csv") return p;
  return path.replace_extension(".csv").string();
}

namespace {

std::string robotSpec(const YamlReader& r) {
  const YAML::Node& root = r.root();
  if (!root["robot"]) r.fail(root, "robot", "missing: the robot the log was recorded on");
  const std::string spec = r.toString(root["robot"], "robot");
  const bool is_path = spec.find('/') != std::string::npos || fs::path(spec).has_extension();
  return is_path ? r.toPath(root["robot"], "robot") : spec;
}

}  // namespace

std::string robotOfLog(const std::string& path) { return robotSpec(YamlReader(sidecarPathOf(path))); }

ExperimentLog readLog(const std::string& path, const Model& m) {
  ExperimentLog log;
  log.csv_path = csvPathOf(path);
  log.sidecar_path = sidecarPathOf(path);
  const int nc = Channels::count(m);

  // Sidecar.
  const YamlReader r(log.sidecar_path);
  const YAML::Node& root = r.root();
  r.checkKeys(root, "", {"robot", "sample_period", "missing", "sensors", "signals", "environment", "initial_state",
                         "synthetic"});
  log.robot = robotSpec(r);
  if (!root["sample_period"]) r.fail(root, "sample_period", "missing: seconds between rows");
  log.sample_period = r.toDouble(root["sample_period"], "sample_period");
  if (!(log.sample_period > 0)) r.fail(root["sample_period"], "sample_period", "must be positive");
  bool mask = false;
  if (root["missing"]) {
    const std::string s = r.toString(root["missing"], "missing");
    if (s == "mask") mask = true;
    else if (s != "error") r.fail(root["missing"], "missing", "expected error or mask");
  }
  std::vector<char> group_on(5, 0);
  if (!root["signals"]) r.fail(root, "signals", "missing: which signals the CSV has (q, imu_attitude, imu_gyro, left_foot, right_foot)");
  for (const std::string& s : r.toStringList(root["signals"], "signals")) {
    int g = -1;
    for (int k = 0; k < 5; ++k)
      if (s == kGroups[k]) g = k;
    if (g < 0) r.fail(root["signals"], "signals", "unknown signal '" + s + "' (expected q, imu_attitude, imu_gyro, left_foot, right_foot)");
    group_on[g] = 1;
  }
  if (const auto s = root["sensors"]) {
    r.checkKeys(s, "sensors", {"imu", "feet"});
    if (s["imu"]) {
      log.imu_frame = r.toString(s["imu"], "sensors.imu");
      const int f = m.frameIndex(log.imu_frame);
      if (f < 0) r.fail(s["imu"], "sensors.imu", "no link named '" + log.imu_frame + "' in " + m.name);
      if (m.frames[f].body != 0) r.fail(s["imu"], "sensors.imu", "the IMU must sit on the root body (" + m.bodies[0].name + ")");
    }
    if (s["feet"]) {
      const auto feet = r.toStringList(s["feet"], "sensors.feet");
      if (feet.size() != 2 || m.left_foot < 0 || feet[0] != m.frames[m.left_foot].name ||
          feet[1] != m.frames[m.right_foot].name)
        r.fail(s["feet"], "sensors.feet", "must be the robot overlay's feet [left, right]");
    }
  }
  if ((group_on[1] || group_on[2]) && log.imu_frame.empty()) log.imu_frame = m.bodies[0].name;
  if ((group_on[3] || group_on[4]) && m.left_foot < 0)
    r.fail(root["signals"], "signals", "foot sensors need the overlay's feet");
  if (const auto e = root["environment"]) log.environment = readEnvironment(r, e);
  if (const auto is = root["initial_state"]) {
    r.checkKeys(is, "initial_state", {"root_position", "root_orientation", "root_velocity", "q", "v"});
    LogInitialState st{m.neutral(), VecX::Zero(m.nv)};
    if (m.floating_base) {
      if (!is["root_position"] || !is["root_orientation"])
        r.fail(is, "initial_state", "needs root_position and root_orientation (x, y, z, w)");
      st.q.head<3>() = toVec3(r, is["root_position"], "initial_state.root_position");
      const auto ro = is["root_orientation"];
      if (!ro.IsSequence() || ro.size() != 4) r.fail(ro, "initial_state.root_orientation", "expected [x, y, z, w]");
      Eigen::Vector4d quat;
      for (int k = 0; k < 4; ++k) quat[k] = r.toDouble(ro[k], "initial_state.root_orientation");
      if (quat.norm() < 1e-9) r.fail(ro, "initial_state.root_orientation", "must not be zero");
      st.q.segment<4>(3) = quat.normalized();
      if (const auto rv = is["root_velocity"]) {
        if (!rv.IsSequence() || rv.size() != 6) r.fail(rv, "initial_state.root_velocity", "expected 6 numbers (linear, angular; root frame)");
        for (int k = 0; k < 6; ++k) st.v[k] = r.toDouble(rv[k], "initial_state.root_velocity");
      }
    }
    for (const char* which : {"q", "v"}) {
      const auto n = is[which];
      if (!n) {
        if (std::string(which) == "q") r.fail(is, "initial_state.q", "missing: the joint values");
        continue;
      }
      r.requireMap(n, std::string("initial_state.") + which);
      std::vector<char> seen(m.nj(), 0);
      for (const auto& kv : n) {
        const std::string name = kv.first.as<std::string>(), key = std::string("initial_state.") + which + "." + name;
        const int j = m.jointIndex(name);
        if (j < 0) r.fail(kv.first, key, "no moving joint of that name in " + m.name);
        seen[j] = 1;
        const double val = r.toDouble(kv.second, key);
        if (std::string(which) == "q") st.q[m.joints[j].q_index] = val;
        else st.v[m.joints[j].v_index] = val;
      }
      if (std::string(which) == "q")
        for (int j = 0; j < m.nj(); ++j)
          if (!seen[j]) r.fail(n, "initial_state.q", "missing joint '" + m.joints[j].name + "'");
    }
    log.initial = st;
  }

  // CSV.
  const config::CsvText csv = config::readCsvText(log.csv_path);
  const std::vector<std::string>& cols = csv.columns;
  const std::vector<std::string> channel_names = Channels::names(m);
  // Column i is time (-1), qd of joint j (j), or channel c (nj + c).
  std::vector<int> target(cols.size(), -2);
  std::vector<char> qd_seen(m.nj(), 0);
  log.present.assign(nc, 0);
  bool time_seen = false;
  for (size_t i = 0; i < cols.size(); ++i) {
    const std::string& c = cols[i];
    if (c == "time") {
      target[i] = -1;
      time_seen = true;
      continue;
    }
    if (c.rfind("qd_", 0) == 0) {
      const int j = m.jointIndex(c.substr(3));
      if (j < 0) throw Error(log.csv_path, 1, c, "no moving joint '" + c.substr(3) + "' in " + m.name);
      qd_seen[j] = 1;
      target[i] = j;
      continue;
    }
    int ch = -1;
    for (int k = 0; k < nc; ++k)
      if (channel_names[k] == c) ch = k;
    if (ch < 0) throw Error(log.csv_path, 1, c, "unknown column (docs/formats.md, \"Experiment log\")");
    if (!group_on[groupOfChannel(m, ch)])
      throw Error(log.csv_path, 1, c, std::string("the sidecar does not list signal ") + kGroups[groupOfChannel(m, ch)] +
                                          " (" + log.sidecar_path + ": signals)");
    log.present[ch] = 1;
    target[i] = m.nj() + ch;
  }
  if (!time_seen) throw Error(log.csv_path, 1, "time", "missing column");
  for (int j = 0; j < m.nj(); ++j)
    if (!qd_seen[j])
      throw Error(log.csv_path, 1, "qd_" + m.joints[j].name, "missing column (q_d is the input: every moving joint needs one)");
  bool any_q = false;
  for (int c = 0; c < nc; ++c) {
    const int g = groupOfChannel(m, c);
    if (g == 0) {
      any_q = any_q || log.present[c];
      continue;
    }
    if (group_on[g] && !log.present[c])
      throw Error(log.csv_path, 1, channel_names[c], std::string("missing column (the sidecar lists signal ") + kGroups[g] + ")");
  }
  if (group_on[0] && !any_q) throw Error(log.csv_path, 1, "q_*", "missing columns (the sidecar lists signal q)");

  std::vector<double> time;
  std::vector<double> qd, meas;
  for (const auto& row : csv.rows) {
    const int lineno = row.line;
    const size_t q0 = qd.size(), c0 = meas.size();
    qd.resize(q0 + m.nj(), 0.0);
    meas.resize(c0 + nc, kNaN);
    double t = 0;
    for (size_t i = 0; i < row.cells.size(); ++i) {
      const bool empty = row.cells[i].empty();
      const double v = empty ? kNaN : csv.number(row, i, config::CsvText::NonFinite::AllowNan);
      if (std::isnan(v)) {
        const bool input = target[i] < m.nj();
        if (input || !mask)
          throw Error(log.csv_path, lineno, cols[i],
                      std::string(empty ? "empty cell" : "NaN") + " in data row " + std::to_string(lineno - 1) +
                          (input ? " (time and q_d must be complete)" : " (the sidecar's missing: mask would mask it)"));
        ++log.masked_cells;
        continue;
      }
      if (target[i] == -1) t = v;
      else if (target[i] < m.nj()) qd[q0 + target[i]] = v;
      else meas[c0 + target[i] - m.nj()] = v;
    }
    if (!time.empty()) {
      const double step = t - time.back();
      if (std::abs(step - log.sample_period) > 1e-6 * log.sample_period + 1e-9)
        throw Error(log.csv_path, lineno, "time",
                    "advances by " + num(step) + " s, the sidecar's sample_period is " + num(log.sample_period) +
                        " s (a gap in the log?)");
    }
    time.push_back(t);
  }
  if (time.empty()) throw Error(log.csv_path, 0, "", "no rows");
  const Eigen::Index rows = static_cast<Eigen::Index>(time.size());
  log.time = time;
  log.qd = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(qd.data(), rows, m.nj());
  log.measured = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(meas.data(), rows, nc);
  if (!log.initial) {
    // The fallback start needs every encoder and the IMU attitude at the first row.
    for (int j = 0; j < m.nj(); ++j)
      if (!log.present[j] || std::isnan(log.measured(0, j)))
        throw Error(log.sidecar_path, 0, "initial_state",
                    "missing, and the first row has no reading of joint '" + m.joints[j].name + "' to start from");
    if (m.floating_base && (!log.present[Channels::attitude(m)] || std::isnan(log.measured(0, Channels::attitude(m)))))
      throw Error(log.sidecar_path, 0, "initial_state", "missing, and the first row has no IMU attitude to start from");
  }
  return log;
}

void writeLog(const ExperimentLog& log, const Model& m, const std::string& extra) {
  const int nc = Channels::count(m);
  const std::vector<std::string> names = Channels::names(m);
  std::string text = "time";
  for (const Joint& j : m.joints) text += ",qd_" + j.name;
  for (int c = 0; c < nc; ++c)
    if (log.present[c]) text += "," + names[c];
  text += '\n';
  for (int r = 0; r < log.rows(); ++r) {
    text += num(log.time[r]);
    // Plain appends: GCC 12 warns falsely (-Wrestrict) on "," + temporary here.
    for (int j = 0; j < m.nj(); ++j) text.append(",").append(num(log.qd(r, j)));
    for (int c = 0; c < nc; ++c) {
      if (!log.present[c]) continue;
      text += ',';
      if (!std::isnan(log.measured(r, c))) text.append(num(log.measured(r, c)));
    }
    text += '\n';
  }
  writeFileAtomically(log.csv_path, text);

  std::vector<char> group_on(5, 0);
  for (int c = 0; c < nc; ++c)
    if (log.present[c]) group_on[groupOfChannel(m, c)] = 1;
  std::string y = "# Experiment log sidecar (docs/formats.md, \"Experiment log\"); the rows are in " +
                  fs::path(log.csv_path).filename().string() + "\n";
  y += "robot: " + log.robot + "\n";
  y += "sample_period: " + num(log.sample_period) + "\n";
  y += "missing: error\n";
  y += "signals: [";
  bool first = true;
  for (int g = 0; g < 5; ++g)
    if (group_on[g]) y += std::string(first ? "" : ", ") + kGroups[g], first = false;
  y += "]\n";
  y += "sensors:\n";
  if (!log.imu_frame.empty()) y += "  imu: " + log.imu_frame + "\n";
  if (m.left_foot >= 0) y += "  feet: [" + m.frames[m.left_foot].name + ", " + m.frames[m.right_foot].name + "]\n";
  y += "environment:\n  planes: [";
  for (size_t i = 0; i < log.environment.planes.size(); ++i) {
    const Plane& p = log.environment.planes[i];
    y += std::string(i ? ", " : "") + "{normal: " + vec(p.normal.data(), 3) + ", offset: " + num(p.offset) + "}";
  }
  y += "]\n  boxes: [";
  for (size_t i = 0; i < log.environment.boxes.size(); ++i) {
    const StaticBox& b = log.environment.boxes[i];
    const Vec3 rv = rotationVector(b.pose.R), size = 2 * b.half_extents;
    y += std::string(i ? ", " : "") + "{center: " + vec(b.pose.p.data(), 3) + ", size: " + vec(size.data(), 3) +
         ", rotation: " + vec(rv.data(), 3) + "}";
  }
  y += "]\n";
  if (log.initial) {
    const LogInitialState& st = *log.initial;
    y += "initial_state:\n";
    if (m.floating_base) {
      y += "  root_position: " + vec(st.q.data(), 3) + "\n";
      y += "  root_orientation: " + vec(st.q.data() + 3, 4) + "\n";
      y += "  root_velocity: " + vec(st.v.data(), 6) + "\n";
    }
    y += "  q: {";
    for (int j = 0; j < m.nj(); ++j) y += (j ? ", " : "") + m.joints[j].name + ": " + num(st.q[m.joints[j].q_index]);
    y += "}\n  v: {";
    for (int j = 0; j < m.nj(); ++j) y += (j ? ", " : "") + m.joints[j].name + ": " + num(st.v[m.joints[j].v_index]);
    y += "}\n";
  }
  y += extra;
  writeFileAtomically(log.sidecar_path, y);
}

}  // namespace simplan
