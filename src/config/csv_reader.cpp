#include "config/csv_reader.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "simplan/error.hpp"

namespace simplan::config {

namespace {

constexpr const char* kBom = "\xEF\xBB\xBF";

std::string trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> splitCells(const std::string& line) {
  std::vector<std::string> cells;
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    cells.push_back(trimmed(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

}  // namespace

std::string describeInvisible(const std::string& s) {
  struct Known {
    const char* bytes;
    const char* name;
  };
  // The invisible characters that reach files through copy and paste or other tools' exports.
  static const Known known[] = {{"\xC2\xA0", "U+00A0 (no-break space)"},
                                {"\xE2\x80\x8B", "U+200B (zero-width space)"},
                                {"\xE2\x80\x8C", "U+200C (zero-width non-joiner)"},
                                {"\xE2\x80\x8D", "U+200D (zero-width joiner)"},
                                {"\xE2\x80\x8E", "U+200E (left-to-right mark)"},
                                {"\xE2\x80\xAF", "U+202F (narrow no-break space)"},
                                {"\xE2\x81\xA0", "U+2060 (word joiner)"},
                                {kBom, "U+FEFF (byte-order mark)"}};
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7F) {
      char code[8];
      std::snprintf(code, sizeof code, "%02X", c);
      return std::string("the control character 0x") + code + (c == '\r' ? " (carriage return)" : c == '\t' ? " (tab)" : "") +
             " at byte " + std::to_string(i + 1);
    }
    for (const Known& k : known)
      if (s.compare(i, std::char_traits<char>::length(k.bytes), k.bytes) == 0)
        return std::string(k.name) + " at byte " + std::to_string(i + 1);
  }
  return "";
}

int CsvText::column(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

double CsvText::number(const Row& r, size_t i, NonFinite allow) const {
  const std::string& cell = r.cells.at(i);
  if (cell.empty()) throw Error(path, r.line, columns[i], "empty cell");
  const char* s = cell.c_str();
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0') {
    const std::string hidden = describeInvisible(cell);
    throw Error(path, r.line, columns[i],
                "not a number: '" + cell + "'" + (hidden.empty() ? "" : " (it holds " + hidden + ")"));
  }
  const bool refused = allow == NonFinite::Refuse ? !std::isfinite(v) : allow == NonFinite::AllowNan && std::isinf(v);
  if (refused) throw Error(path, r.line, columns[i], "not a finite number: '" + cell + "'");
  return v;
}

CsvText readCsvText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, 0, "", "cannot open file");
  CsvText t;
  t.path = path;
  std::string line;
  int lineno = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++lineno;
    if (lineno == 1 && line.compare(0, 3, kBom) == 0) line.erase(0, 3);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trimmed(line).empty()) continue;
    std::vector<std::string> cells = splitCells(line);
    if (!header) {
      header = true;
      for (size_t i = 0; i < cells.size(); ++i) {
        if (cells[i].empty()) throw Error(path, lineno, "", "empty column name in the header (column " + std::to_string(i + 1) + ")");
        const std::string hidden = describeInvisible(cells[i]);
        if (!hidden.empty()) throw Error(path, lineno, cells[i], "the column name holds " + hidden);
        for (size_t k = 0; k < i; ++k)
          if (cells[k] == cells[i]) throw Error(path, lineno, cells[i], "column given twice");
      }
      t.columns = std::move(cells);
      continue;
    }
    if (cells.size() != t.columns.size())
      throw Error(path, lineno, "",
                  std::to_string(cells.size()) + " cells where the header has " + std::to_string(t.columns.size()));
    t.rows.push_back({lineno, std::move(cells)});
  }
  if (!header) throw Error(path, 1, "", "empty file");
  return t;
}

}  // namespace simplan::config
