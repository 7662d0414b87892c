#pragma once
// The one reader of the CSV files simplan takes in (trajectories, joint targets, experiment logs).
// Files from other tools differ from ours in ways a person cannot see: Excel, MATLAB on Windows and
// Python's csv module end lines with CRLF, editors on Windows start files with a UTF-8 byte-order
// mark, spreadsheets pad cells with spaces and end files with empty lines. All of these read as the
// plain file would; any other invisible character left in a header or a cell is named in the error.
#include <string>
#include <vector>

namespace simplan::config {

struct CsvText {
  struct Row {
    int line = 0;                    // 1-based line of the file, for messages
    std::vector<std::string> cells;  // as many as columns, each without surrounding spaces
  };
  std::string path;
  std::vector<std::string> columns;  // the header's names
  std::vector<Row> rows;             // empty lines skipped

  int column(const std::string& name) const;  // -1 when absent
  // Which values beside finite numbers a cell may hold: a log's measurements may be NaN (masked);
  // simplan's own recordings may hold anything a diverged rollout wrote.
  enum class NonFinite { Refuse, AllowNan, Allow };
  // Cell i of row r as a number; anything else (empty, text, an invisible character, a refused
  // non-finite value) throws Error naming the file, the line and the column.
  double number(const Row& r, size_t i, NonFinite allow = NonFinite::Refuse) const;
};

// Throws Error (file, line, column) on a missing or empty file, an empty or duplicate column name,
// an invisible character in a name, or a row whose cell count differs from the header's.
CsvText readCsvText(const std::string& path);

// "" when s holds only visible characters, else which invisible one and where ("U+00A0 (no-break
// space) at byte 3").
std::string describeInvisible(const std::string& s);

}  // namespace simplan::config
