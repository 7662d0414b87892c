// simplan: one binary, one subcommand per job.
#include <CLI/CLI.hpp>

#include <iostream>

#include "cli/commands.hpp"
#include "simplan/error.hpp"

namespace {

void addRobotOptions(CLI::App* cmd, simplan::cli::RobotArgs& r, bool allow_fixed_base) {
  cmd->add_option("robot", r.robot, "URDF file, robot overlay .yaml, or bundled robot name")->required();
  cmd->add_option("--package-path", r.package_paths, "resolve package://NAME/ to DIR (NAME=DIR, repeatable)");
  cmd->add_flag("--ignore-missing-meshes", r.ignore_missing_meshes,
                "treat a missing collision mesh as a warning instead of an error");
  if (allow_fixed_base) cmd->add_flag("--fixed-base", r.fixed_base, "fix the root link to the world");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"simplan: whole-body multi-contact motion planning by simulation"};
  app.require_subcommand(1);

  simplan::cli::InfoArgs info;
  auto* info_cmd = app.add_subcommand("info", "load a robot and print what simplan makes of it");
  addRobotOptions(info_cmd, info.robot, true);
  info_cmd->add_flag("--json", info.json, "print one JSON object");

  simplan::cli::FdArgs fd;
  auto* fd_cmd = app.add_subcommand("fd", "forward dynamics at one state (JSON in, JSON out)");
  addRobotOptions(fd_cmd, fd.robot, true);
  fd_cmd->add_option("--state", fd.state_file, "STATE.json: {\"q\": {joint: value}, \"v\": ..., \"tau\": ...}")
      ->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }

  try {
    if (*info_cmd) return simplan::cli::runInfo(info);
    if (*fd_cmd) return simplan::cli::runFd(fd);
  } catch (const simplan::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
