// The MAT5 writer (matio) and the conversion of a planning run into MATLAB variables.
#include <matio.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

#include "simplan/error.hpp"
#include "simplan/mat_export.hpp"
#include "simplan/problem.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/run_folder.hpp"

namespace simplan {
namespace mat {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

Value Value::scalar(double x) { return matrix(1, 1, {x}); }
Value Value::logical(bool b) {
  Value v;
  v.kind = Kind::Logical;
  v.rows = v.cols = 1;
  v.numbers = {b ? 1.0 : 0.0};
  return v;
}
Value Value::string(std::string s) {
  Value v;
  v.kind = Kind::String;
  v.text = std::move(s);
  return v;
}
Value Value::matrix(size_t rows, size_t cols, std::vector<double> column_major) {
  Value v;
  v.kind = Kind::Matrix;
  v.rows = rows;
  v.cols = cols;
  v.numbers = std::move(column_major);
  return v;
}
Value Value::column(std::vector<double> x) {
  const size_t n = x.size();
  return matrix(n, n ? 1 : 0, std::move(x));
}
Value Value::row(std::vector<double> x) {
  const size_t n = x.size();
  return matrix(n ? 1 : 0, n, std::move(x));
}
Value Value::structure() {
  Value v;
  v.kind = Kind::Struct;
  return v;
}
Value Value::cellOfStrings(const std::vector<std::string>& s) {
  Value v;
  v.kind = Kind::Cell;
  for (const auto& x : s) v.elements.push_back(string(x));
  return v;
}

Value& Value::set(const std::string& name, Value v) {
  const std::string f = fieldName(name);
  for (auto& [k, old] : fields)
    if (k == f) {
      old = std::move(v);
      return old;
    }
  fields.push_back({f, std::move(v)});
  return fields.back().value;
}

const Value* Value::get(const std::string& name) const {
  for (const auto& [k, v] : fields)
    if (k == name) return &v;
  return nullptr;
}

std::string fieldName(const std::string& name) {
  std::string s;
  for (char c : name) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  // insert, not "x" + s: GCC 12 warns falsely (-Wrestrict) on that operator+.
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) s.insert(s.begin(), 'x');
  if (s.size() > 63) s.resize(63);
  return s;
}

namespace {

// Adds a field whose sanitized name may collide with an earlier one ("a-b" and "a_b").
void addUnique(Value& st, const std::string& key, Value v) {
  std::string f = fieldName(key);
  for (int k = 2; st.get(f); ++k) {
    const std::string suffix = std::string("_").append(std::to_string(k));
    f = fieldName(key).substr(0, 63 - suffix.size());
    f.append(suffix);
  }
  st.fields.push_back({f, std::move(v)});
}

Value fromJsonValue(const ojson& j);

Value numberArray(const ojson& a) {
  std::vector<double> x;
  for (const auto& e : a) x.push_back(e.is_null() ? std::numeric_limits<double>::quiet_NaN() : e.get<double>());
  return Value::row(std::move(x));
}

bool isNumberArray(const ojson& a) {
  bool any_number = false;
  for (const auto& e : a) {
    if (!e.is_number() && !e.is_null()) return false;
    any_number = any_number || e.is_number();
  }
  return any_number;
}

Value fromJsonValue(const ojson& j) {
  if (j.is_null()) return Value::matrix(0, 0, {});
  if (j.is_boolean()) return Value::logical(j.get<bool>());
  if (j.is_number()) return Value::scalar(j.get<double>());
  if (j.is_string()) return Value::string(j.get<std::string>());
  if (j.is_object()) {
    Value s = Value::structure();
    for (const auto& [k, v] : j.items()) addUnique(s, k, fromJsonValue(v));
    return s;
  }
  // An array.
  if (j.empty()) return Value::matrix(0, 0, {});
  if (isNumberArray(j)) return numberArray(j);
  bool matrix = true;
  for (const auto& e : j) matrix = matrix && e.is_array() && e.size() == j.front().size() && isNumberArray(e);
  if (matrix) {
    const size_t rows = j.size(), cols = j.front().size();
    std::vector<double> x(rows * cols);
    for (size_t r = 0; r < rows; ++r)
      for (size_t c = 0; c < cols; ++c) {
        const auto& e = j[r][c];
        x[c * rows + r] = e.is_null() ? std::numeric_limits<double>::quiet_NaN() : e.get<double>();
      }
    return Value::matrix(rows, cols, std::move(x));
  }
  std::vector<Value> elements;
  for (const auto& e : j) elements.push_back(fromJsonValue(e));
  bool same_fields = true;
  for (const auto& e : elements) {
    same_fields = same_fields && e.kind == Value::Kind::Struct && e.fields.size() == elements.front().fields.size();
    if (!same_fields) break;
    for (size_t f = 0; f < e.fields.size(); ++f)
      same_fields = same_fields && e.fields[f].name == elements.front().fields[f].name;
  }
  Value v;
  v.kind = same_fields ? Value::Kind::StructArray : Value::Kind::Cell;
  v.elements = std::move(elements);
  return v;
}

ojson yamlToJson(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      ojson o = ojson::object();
      for (const auto& kv : n) o[kv.first.as<std::string>()] = yamlToJson(kv.second);
      return o;
    }
    case YAML::NodeType::Sequence: {
      ojson a = ojson::array();
      for (const auto& e : n) a.push_back(yamlToJson(e));
      return a;
    }
    case YAML::NodeType::Scalar: {
      const std::string s = n.Scalar();
      // A quoted scalar is a string whatever it spells.
      if (n.Tag() == "!") return s;
      if (s == "true" || s == "True" || s == "TRUE") return true;
      if (s == "false" || s == "False" || s == "FALSE") return false;
      if (s == "null" || s == "~" || s.empty()) return nullptr;
      char* end = nullptr;
      const double x = std::strtod(s.c_str(), &end);
      if (end != s.c_str() && *end == '\0' && std::isfinite(x)) return x;
      return s;
    }
    default:
      return nullptr;
  }
}

// UTF-8 to UTF-16 code units; a malformed byte becomes U+FFFD, a code point past the BMP a pair.
std::vector<std::uint16_t> utf16(const std::string& s) {
  std::vector<std::uint16_t> out;
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    int extra = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    std::uint32_t cp = extra == 0 ? c : extra == 1 ? c & 0x1f : extra == 2 ? c & 0x0f : c & 0x07;
    bool ok = extra >= 0 && i + extra < s.size() + (extra == 0 ? 1 : 0);
    for (int k = 1; ok && k <= extra; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      ok = (d >> 6) == 2;
      cp = (cp << 6) | (d & 0x3f);
    }
    if (!ok) {
      out.push_back(0xfffd);
      ++i;
      continue;
    }
    i += 1 + extra;
    if (cp >= 0x10000) {
      cp -= 0x10000;
      out.push_back(static_cast<std::uint16_t>(0xd800 + (cp >> 10)));
      out.push_back(static_cast<std::uint16_t>(0xdc00 + (cp & 0x3ff)));
    } else {
      out.push_back(static_cast<std::uint16_t>(cp));
    }
  }
  return out;
}

// matio's variables, freed by their owner: a struct or cell frees the fields set into it.
struct VarDeleter {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using VarPtr = std::unique_ptr<matvar_t, VarDeleter>;

VarPtr toMatvar(const char* name, const Value& v, const std::string& path) {
  size_t dims[2] = {v.rows, v.cols};
  matvar_t* m = nullptr;
  switch (v.kind) {
    case Value::Kind::Matrix:
      m = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                        v.numbers.empty() ? nullptr : const_cast<double*>(v.numbers.data()), 0);
      break;
    case Value::Kind::Logical: {
      unsigned char b = v.numbers.at(0) != 0;
      dims[0] = dims[1] = 1;
      m = Mat_VarCreate(name, MAT_C_UINT8, MAT_T_UINT8, 2, dims, &b, MAT_F_LOGICAL);
      break;
    }
    case Value::Kind::String: {
      // UTF-16 code units: matio writes 8-bit chars of a compressed variable as miUTF8, which
      // Octave 7 cannot read ("load: invalid element type"); miUINT16 is what MATLAB itself writes.
      const std::vector<std::uint16_t> u = utf16(v.text);
      dims[0] = u.empty() ? 0 : 1;
      dims[1] = u.size();
      m = Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT16, 2, dims,
                        u.empty() ? nullptr : const_cast<std::uint16_t*>(u.data()), 0);
      break;
    }
    case Value::Kind::Struct:
    case Value::Kind::StructArray: {
      const bool array = v.kind == Value::Kind::StructArray;
      const Value& proto = array ? v.elements.front() : v;
      std::vector<const char*> names;
      for (const auto& [k, x] : proto.fields) names.push_back(k.c_str());
      dims[0] = 1;
      dims[1] = array ? v.elements.size() : 1;
      m = Mat_VarCreateStruct(name, 2, dims, names.empty() ? nullptr : names.data(),
                              static_cast<unsigned>(names.size()));
      if (!m) break;
      VarPtr owner(m);
      for (size_t e = 0; e < dims[1]; ++e) {
        const Value& el = array ? v.elements[e] : v;
        for (size_t f = 0; f < el.fields.size(); ++f) {
          VarPtr field = toMatvar(nullptr, el.fields[f].value, path);
          Mat_VarSetStructFieldByIndex(m, f, e, field.release());
        }
      }
      return owner;
    }
    case Value::Kind::Cell: {
      dims[0] = v.elements.empty() ? 0 : 1;
      dims[1] = v.elements.size();
      m = Mat_VarCreate(name, MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
      if (!m) break;
      VarPtr owner(m);
      for (size_t e = 0; e < v.elements.size(); ++e)
        Mat_VarSetCell(m, static_cast<int>(e), toMatvar(nullptr, v.elements[e], path).release());
      return owner;
    }
  }
  if (!m) throw Error(path, 0, name ? name : "", "matio could not create the variable");
  return VarPtr(m);
}

}  // namespace

Value fromJson(const std::string& text, const std::string& source) {
  try {
    return fromJsonValue(ojson::parse(text));
  } catch (const ojson::exception& e) {
    throw Error(source, 0, "", std::string("not valid JSON: ") + e.what());
  }
}

Value fromYaml(const std::string& text, const std::string& source) {
  try {
    return fromJsonValue(yamlToJson(YAML::Load(text)));
  } catch (const YAML::Exception& e) {
    throw Error(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "not valid YAML: " + e.msg);
  }
}

void write(const std::string& path, const std::vector<std::pair<std::string, Value>>& variables) {
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const std::string tmp = path + ".tmp";
  // The default header holds the time of writing, which would make equal runs differ.
  mat_t* file = Mat_CreateVer(tmp.c_str(), "MATLAB 5.0 MAT-file, written by simplan", MAT_FT_MAT5);
  if (!file) throw Error(path, 0, "", "cannot create file");
  bool ok = true;
  for (const auto& [name, value] : variables) {
    VarPtr var = toMatvar(fieldName(name).c_str(), value, path);
    ok = ok && Mat_VarWrite(file, var.get(), MAT_COMPRESSION_ZLIB) == 0;
  }
  ok = Mat_Close(file) == 0 && ok;
  std::error_code ec;
  if (!ok) {
    fs::remove(tmp, ec);
    throw Error(path, 0, "", "matio failed to write the file");
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error(path, 0, "", "cannot rename the temporary file into place");
  }
}

}  // namespace mat

namespace {

namespace fs = std::filesystem;
using mat::Value;

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, 0, "", "cannot open file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// rows x cols column-major from the named columns of a row-major table; absent columns are NaN.
Value columnsOf(const CsvTable& t, const std::vector<std::string>& names) {
  const size_t n = t.rows();
  std::vector<double> x(n * names.size(), std::numeric_limits<double>::quiet_NaN());
  for (size_t c = 0; c < names.size(); ++c) {
    const int col = t.column(names[c]);
    if (col < 0) continue;
    for (size_t r = 0; r < n; ++r) x[c * n + r] = t.at(r, col);
  }
  return Value::matrix(n, names.size(), std::move(x));
}

bool startsWith(const std::string& s, const std::string& p) { return s.rfind(p, 0) == 0; }

Value trajectoryValue(const CsvTable& t) {
  std::vector<std::string> joints;
  for (const auto& c : t.columns)
    if (startsWith(c, "q_")) joints.push_back(c.substr(2));
  auto prefixed = [&](const std::string& p) {
    std::vector<std::string> v;
    for (const auto& j : joints) v.push_back(p + j);
    return v;
  };
  std::vector<std::string> known{"time"};
  Value tr = Value::structure();
  tr.set("time", columnsOf(t, {"time"}));
  for (const char* p : {"qd_", "q_", "qdot_", "tau_"}) {
    const auto names = prefixed(p);
    tr.set(std::string(p).substr(0, std::string(p).size() - 1), columnsOf(t, names));
    known.insert(known.end(), names.begin(), names.end());
  }
  const std::vector<std::string> pos{"root_x", "root_y", "root_z"}, rot{"root_rx", "root_ry", "root_rz"};
  tr.set("root_position", columnsOf(t, pos));
  const Value rv = columnsOf(t, rot);
  tr.set("root_rotation", rv);
  known.insert(known.end(), pos.begin(), pos.end());
  known.insert(known.end(), rot.begin(), rot.end());
  // Roll, pitch, yaw: what the reference's attitude plots show; derived here once so that MATLAB
  // and Octave users read the same numbers.
  const size_t n = t.rows();
  std::vector<double> rpy(n * 3);
  for (size_t r = 0; r < n; ++r) {
    const Vec3 a = rollPitchYaw(rotationFromVector(Vec3(rv.numbers[r], rv.numbers[n + r], rv.numbers[2 * n + r])));
    for (int k = 0; k < 3; ++k) rpy[k * n + r] = a[k];
  }
  tr.set("root_rpy", Value::matrix(n, 3, std::move(rpy)));
  for (const char* foot : {"lfoot", "rfoot"}) {
    std::vector<std::string> names;
    for (const char* c : {"fx", "fy", "fz", "mx", "my", "mz"}) names.push_back(std::string(foot) + "_" + c);
    tr.set(std::string(foot) + "_wrench", columnsOf(t, names));
    known.insert(known.end(), names.begin(), names.end());
  }
  for (const char* c : {"touching", "sticking", "sliding", "env_collisions", "self_collisions", "clamped"}) {
    tr.set(c, columnsOf(t, {c}));
    known.push_back(c);
  }
  tr.set("joint_names", Value::cellOfStrings(joints));
  tr.set("wrench_components", Value::cellOfStrings({"fx", "fy", "fz", "mx", "my", "mz"}));
  Value extra = Value::structure();
  for (const auto& c : t.columns)
    if (std::find(known.begin(), known.end(), c) == known.end()) extra.set(c, columnsOf(t, {c}));
  tr.set("extra", std::move(extra));
  tr.set("source", Value::string(t.path));
  return tr;
}

Value historyValue(const CsvTable& t) {
  Value h = Value::structure();
  for (const auto& c : t.columns) h.set(c, columnsOf(t, {c}));
  h.set("source", Value::string(t.path));
  return h;
}

Value problemValue(const std::string& problem_path) {
  const Model model = loadRobot(robotPathOf(problem_path), {});
  const Problem problem = readProblem(problem_path, model);
  const std::string text = readText(problem_path);
  Value p = Value::structure();
  p.set("path", Value::string(problem_path));
  p.set("robot", Value::string(model.name));
  p.set("robot_path", Value::string(problem.robot_path));
  p.set("dt", Value::scalar(problem.sim.dt));
  std::vector<std::string> names;
  std::vector<double> lower, upper, effort, velocity, kp, kd;
  for (const Joint& j : model.joints) {
    names.push_back(j.name);
    lower.push_back(j.lower);
    upper.push_back(j.upper);
    effort.push_back(j.effort_limit);
    velocity.push_back(j.velocity_limit);
    kp.push_back(j.kp);
    kd.push_back(j.kd);
  }
  p.set("joint_names", Value::cellOfStrings(names));
  p.set("joint_lower", Value::row(lower));
  p.set("joint_upper", Value::row(upper));
  p.set("effort_limit", Value::row(effort));
  p.set("velocity_limit", Value::row(velocity));
  p.set("kp", Value::row(kp));
  p.set("kd", Value::row(kd));
  p.set("total_mass", Value::scalar(model.totalMass()));
  p.set("left_foot", Value::string(model.left_foot >= 0 ? model.frames[model.left_foot].name : ""));
  p.set("right_foot", Value::string(model.right_foot >= 0 ? model.frames[model.right_foot].name : ""));
  p.set("start_joints", Value::row(std::vector<double>(problem.start_joints.data(),
                                                       problem.start_joints.data() + problem.start_joints.size())));
  p.set("goal_joints", Value::row(std::vector<double>(problem.goal_joints.data(),
                                                      problem.goal_joints.data() + problem.goal_joints.size())));
  p.set("file", mat::fromYaml(text, problem_path));
  p.set("text", Value::string(text));
  return p;
}

Value documentValue(const std::string& path) {
  const std::string text = readText(path);
  const std::string ext = fs::path(path).extension().string();
  Value v = ext == ".json" ? mat::fromJson(text, path) : mat::fromYaml(text, path);
  if (v.kind != Value::Kind::Struct) {
    Value s = Value::structure();
    s.set("value", std::move(v));
    v = std::move(s);
  }
  v.set("source", Value::string(path));
  return v;
}

}  // namespace

void exportRunMat(const std::string& run_dir, const std::string& mat_path, const MatExportOptions& o) {
  if (!fs::is_directory(run_dir)) throw Error(run_dir, 0, "", "no such run folder");
  const fs::path dir(run_dir);
  const std::string result_path = (dir / "result.json").string();
  Value result = mat::fromJson(readText(result_path), result_path);
  if (result.kind != Value::Kind::Struct) throw Error(result_path, 0, "", "not a planning result (not an object)");
  const CsvTable trajectory = readCsvTable((dir / "best_trajectory.csv").string());

  std::vector<std::pair<std::string, Value>> vars;
  vars.emplace_back("trajectory", trajectoryValue(trajectory));
  const fs::path history = dir / "history.csv";
  if (fs::exists(history)) vars.emplace_back("history", historyValue(readCsvTable(history.string())));
  vars.emplace_back("result", std::move(result));
  vars.emplace_back("problem", problemValue(runProblemPath(run_dir, o.problem)));

  std::string ident = o.identification;
  if (ident.empty())
    for (const char* name : {"identified.yaml", "identification.yaml", "identification.json"})
      if (fs::exists(dir / name)) {
        ident = (dir / name).string();
        break;
      }
  if (!ident.empty()) vars.emplace_back("identification", documentValue(ident));
  if (!o.accuracy.empty()) vars.emplace_back("accuracy", documentValue(o.accuracy));

  Value info = Value::structure();
  info.set("format", Value::scalar(1));
  info.set("run_dir", Value::string(run_dir));
  info.set("docs", Value::string("docs/formats.md (MATLAB export)"));
  vars.emplace_back("simplan", std::move(info));
  mat::write(mat_path, vars);
}

}  // namespace simplan
