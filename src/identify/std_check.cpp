// checkStandardDeviations: are a fit's standard deviations as large as its errors?
#include <cmath>
#include <cstdio>
#include <sstream>

#include "simplan/error.hpp"
#include "simplan/identify.hpp"

namespace simplan {

StdCheck checkStandardDeviations(const std::vector<std::string>& names, const std::vector<VecX>& truth,
                                 const std::vector<VecX>& value, const std::vector<VecX>& stdev, double limit) {
  if (truth.size() != value.size() || value.size() != stdev.size())
    throw Error("", 0, "checkStandardDeviations", "truth, values and std need one entry per fit");
  const int P = static_cast<int>(names.size());
  for (size_t f = 0; f < value.size(); ++f)
    if (truth[f].size() != P || value[f].size() != P || stdev[f].size() != P)
      throw Error("", 0, "checkStandardDeviations", "fit " + std::to_string(f) + " does not have one entry per parameter");
  StdCheck c;
  c.limit = limit;
  c.passed = true;
  for (int i = 0; i < P; ++i) {
    StdCheck::Row r;
    r.name = names[i];
    double sum2 = 0;
    for (size_t f = 0; f < value.size(); ++f) {
      if (std::isnan(truth[f][i])) continue;
      if (!(stdev[f][i] > 0)) {
        ++r.without_std;
        continue;
      }
      const double z = (value[f][i] - truth[f][i]) / stdev[f][i];
      sum2 += z * z;
      r.max_abs_z = std::max(r.max_abs_z, std::abs(z));
      ++r.fits;
    }
    if (r.fits + r.without_std == 0) {
      c.rows.push_back(r);  // nothing to check: no truth
      continue;
    }
    r.rms_z = r.fits > 0 ? std::sqrt(sum2 / r.fits) : 0;
    r.covered = r.without_std == 0 && r.max_abs_z <= limit;
    c.passed = c.passed && r.covered;
    c.rows.push_back(r);
  }
  return c;
}

std::string StdCheck::report() const {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%-30s %5s %8s %10s  %s\n", "parameter", "fits", "RMS z", "max |z|", "verdict");
  o << buf;
  for (const Row& r : rows) {
    const char* verdict = r.fits + r.without_std == 0 ? "no truth"
                          : r.without_std > 0        ? "no std in some fits"
                          : r.covered                ? (r.rms_z < 0.3 ? "covered (conservative)" : "covered")
                                                     : "overconfident";
    std::snprintf(buf, sizeof buf, "%-30s %5d %8.3g %10.3g  %s\n", r.name.c_str(), r.fits, r.rms_z, r.max_abs_z, verdict);
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "std check: %s (every error within %.3g std)\n", passed ? "passed" : "FAILED", limit);
  o << buf;
  return o.str();
}

}  // namespace simplan
