// simplan apply-params: a robot overlay with identification parameter values applied (mass scales,
// centre-of-mass offsets, gains, contact values, encoder offsets): a hidden "real" robot for
// problems/sim_to_real, or any variant of a robot written in the identification's vocabulary.
#include <cstdio>

#include "cli/commands.hpp"
#include "simplan/identify.hpp"

namespace simplan::cli {

int runApplyParams(const ApplyParamsArgs& args) {
  const Model model = loadRobot(args.robot, {});
  VecX x;
  const ParameterSet set = readTrueParameters(args.params, model, x);
  writeFittedOverlay(args.out, model, set, x, false);
  std::printf("apply-params: wrote %s, %s with the %d values of %s applied\n", args.out.c_str(), model.name.c_str(),
              set.size(), args.params.c_str());
  return 0;
}

}  // namespace simplan::cli
