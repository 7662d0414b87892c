#pragma once
// Errors a user can cause (bad files, bad keys, bad arguments). Each carries where it happened so
// that the CLI can print one line "file:line: key: message" and exit with code 2.
#include <stdexcept>
#include <string>

namespace simplan {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  // file may be empty; line <= 0 means "no line"; key may be empty.
  Error(const std::string& file, int line, const std::string& key, const std::string& message)
      : std::runtime_error(format(file, line, key, message)) {}

  static std::string format(const std::string& file, int line, const std::string& key,
                            const std::string& message) {
    // Plain appends: GCC 12 warns falsely (-Wrestrict) on chained operator+ of temporaries here.
    std::string s;
    if (!file.empty()) {
      s.append(file);
      if (line > 0) s.append(":").append(std::to_string(line));
      s.append(": ");
    }
    if (!key.empty()) s.append("'").append(key).append("': ");
    s.append(message);
    return s;
  }
};

}  // namespace simplan
