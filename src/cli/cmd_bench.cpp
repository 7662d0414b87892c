// simplan bench sim: the reference's Fig. 2 scenario (from standing under PD hold of the initial
// posture, the robot topples onto flat ground, 10 s at 1 ms), timed in simplan and, side by side in
// the same process, in MuJoCo.
#include <algorithm>
#include <chrono>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#ifdef __linux__
#include <sched.h>
#endif

#include "cli/commands.hpp"
#include "simplan/mujoco_robot.hpp"
#include "simplan/simulator.hpp"

namespace simplan::cli {

namespace {

// Standing posture, root pitched forward by `tilt`, lowest vertex on the ground.
VecX toppleStart(const Model& m, double tilt) {
  const auto it = m.postures.find("stand");
  return configurationOnGround(m, it != m.postures.end() ? it->second : VecX(VecX::Zero(m.nj())), tilt);
}

// Keeps the timed runs on the CPU they start on. Unpinned on these 2-core virtual machines, the
// scheduler moves a run between the cores now and then, and the medians of repeated runs of the
// same binary spread by 30% (320k to 460k steps/s on biped12); pinned back to back, they agreed
// within 3% (439k to 463k). Runs minutes apart can still differ more with the shared host's load.
// Returns the CPU, or -1 where pinning is unavailable.
int pinToCurrentCpu() {
#ifdef __linux__
  const int cpu = sched_getcpu();
  if (cpu < 0) return -1;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(0, sizeof(set), &set) == 0 ? cpu : -1;
#else
  return -1;
#endif
}

}  // namespace

int runBenchSim(const BenchSimArgs& args) {
  const Model model = loadRobot(args.robot.robot, args.robot.options());
  const VecX q0 = toppleStart(model, args.tilt);
  const VecX target = q0.tail(model.nj());
  const VecX v0 = VecX::Zero(model.nv);

  SimOptions opt;
  opt.dt = 1e-3;
  const Simulator sim(model, Environment::flatGround(), opt);
  SimData d(sim);
  std::unique_ptr<MujocoRobot> mj;
  if (args.vs_mujoco) mj = std::make_unique<MujocoRobot>(model);

  const int cpu = pinToCurrentCpu();
  std::vector<double> ours, theirs;
  double touching_sum = 0, mj_contacts = 0;
  Vec3 our_end = Vec3::Zero(), mj_end = Vec3::Zero();
  for (int rep = 0; rep < args.repeats; ++rep) {
    reset(sim, d, q0, v0);
    touching_sum = 0;
    auto t0 = std::chrono::steady_clock::now();
    for (long k = 0; k < args.steps; ++k) {
      step(sim, d, target);
      touching_sum += d.sensors.touching;
    }
    ours.push_back(args.steps / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    our_end = d.q.head<3>();
    if (mj) {
      mj->setState(q0, v0);
      mj->forward();
      mj_contacts = 0;
      t0 = std::chrono::steady_clock::now();
      for (long k = 0; k < args.steps; ++k) {
        mj->step(target);
        mj_contacts += mj->ncon();
      }
      theirs.push_back(args.steps / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      mj_end = mj->rootPose().p;
    }
  }

  const double rate = median(ours);
  const double mj_rate = mj ? median(theirs) : 0.0;
  if (args.json) {
    nlohmann::ordered_json j;
    j["robot"] = model.name;
    j["dof"] = model.nj();
    j["vertices"] = model.nvertex();
    j["steps"] = args.steps;
    j["repeats"] = args.repeats;
    j["cpu"] = cpu;
    j["steps_per_s"] = rate;
    j["mean_touching_vertices"] = touching_sum / args.steps;
    j["mujoco_steps_per_s"] = mj ? nlohmann::ordered_json(mj_rate) : nlohmann::ordered_json(nullptr);
    j["ratio"] = mj ? nlohmann::ordered_json(rate / mj_rate) : nlohmann::ordered_json(nullptr);
    if (mj) j["mujoco_mean_contacts"] = mj_contacts / args.steps;
    j["final_root_height"] = our_end.z();
    if (mj) j["mujoco_final_root_height"] = mj_end.z();
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << std::fixed << std::setprecision(0) << "robot " << model.name << ": " << model.nj() << " DoF, "
            << model.nvertex() << " vertices; topple from standing (tilt " << std::setprecision(2) << args.tilt
            << " rad), " << args.steps << " steps of 1 ms, median of " << args.repeats
            << (cpu >= 0 ? ", pinned to CPU " + std::to_string(cpu) : std::string(", not pinned")) << "\n"
            << std::setprecision(0) << "  simplan " << rate << " steps/s, " << std::setprecision(1)
            << touching_sum / args.steps << " vertices touching on average, root ends at z = "
            << std::setprecision(3) << our_end.z() << " m\n";
  if (mj)
    std::cout << std::setprecision(0) << "  MuJoCo  " << mj_rate << " steps/s, " << std::setprecision(1)
              << mj_contacts / args.steps << " contacts on average, root ends at z = " << std::setprecision(3)
              << mj_end.z() << " m\n"
              << std::setprecision(2) << "  ratio   " << rate / mj_rate << "\n";
  return 0;
}

}  // namespace simplan::cli
