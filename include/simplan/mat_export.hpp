#pragma once
// MATLAB export of a planning run (simplan export, and run.mat in every plan folder): a MAT5 file,
// written with matio, that MATLAB and GNU Octave load with `load`. Variables (docs/formats.md):
//   trajectory      best_trajectory.csv split by meaning: time, qd, q, qdot, tau (rows x joints),
//                   root_position, root_rotation, root_rpy, lfoot_wrench, rfoot_wrench, the counts,
//                   joint_names; columns it does not know in `extra`
//   history         history.csv, one field per column (absent for a run without one, e.g. refine's)
//   result          result.json as a struct (every term, the gene, the elite, stage 2 ...)
//   problem         the problem file as a struct plus its text, the robot's joint names and limits
//   identification  an identification result (YAML or JSON) when one is given or in the run folder
//   accuracy        `simplan bench accuracy --json` output when given
//   simplan         what wrote the file
#include <string>
#include <utility>
#include <vector>

namespace simplan {

namespace mat {

struct Field;

// A MATLAB value: a real double matrix (column-major), a logical, a char row, a struct (scalar,
// or a 1 x n struct array when every element has the same fields), or a cell row.
struct Value {
  enum class Kind { Matrix, Logical, String, Struct, StructArray, Cell } kind = Kind::Matrix;
  size_t rows = 0, cols = 0;
  std::vector<double> numbers;  // Matrix: rows x cols, column-major; Logical: one 0/1
  std::string text;             // String
  // Struct. Field, not std::pair: a pair needs Value complete where Value declares it (clang).
  std::vector<Field> fields;
  std::vector<Value> elements;  // StructArray (each a Struct with the same fields), Cell

  static Value scalar(double x);
  static Value logical(bool b);
  static Value string(std::string s);
  static Value matrix(size_t rows, size_t cols, std::vector<double> column_major);
  static Value column(std::vector<double> v);
  static Value row(std::vector<double> v);
  static Value structure();
  static Value cellOfStrings(const std::vector<std::string>& s);

  // Struct: adds (or replaces) a field; the name is made a valid MATLAB identifier.
  Value& set(const std::string& name, Value v);
  const Value* get(const std::string& name) const;
};

struct Field {
  std::string name;
  Value value;
};

// A valid MATLAB field name: letters, digits and underscores, starting with a letter, at most 63
// characters ("l-knee" -> "l_knee", "1st" -> "x1st").
std::string fieldName(const std::string& name);

// Parses JSON / YAML text into a Value: objects -> structs (arrays of objects with equal keys ->
// struct arrays), numbers -> doubles, booleans -> logicals, null -> [], arrays of numbers -> rows,
// rectangular arrays of number arrays -> matrices, anything else -> cells. YAML scalars that read as
// numbers or booleans become those. Throws Error naming `source` on a syntax error.
Value fromJson(const std::string& text, const std::string& source);
Value fromYaml(const std::string& text, const std::string& source);

// Writes a MAT5 file (zlib-compressed, with a fixed header text so that the same values give the
// same bytes) through a temporary file and a rename. Throws Error naming the file on failure.
void write(const std::string& path, const std::vector<std::pair<std::string, Value>>& variables);

}  // namespace mat

struct MatExportOptions {
  std::string problem;         // problem YAML; default: the run's (result.json)
  std::string identification;  // identification result (.yaml/.yml/.json); default: the run folder's
                               // identified.yaml / identification.json when present
  std::string accuracy;        // `simplan bench accuracy --json` output to include
};

// Reads the run folder (result.json and best_trajectory.csv required, history.csv optional) and
// writes mat_path. Throws Error naming the file at fault.
void exportRunMat(const std::string& run_dir, const std::string& mat_path, const MatExportOptions& options = {});

}  // namespace simplan
