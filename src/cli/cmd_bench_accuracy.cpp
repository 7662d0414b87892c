// simplan bench accuracy: the reference's Fig. 4 (simulation accuracy against the time step). Two
// scenarios at dt = 1e-5 ... 1e-2 s: the robot dropping onto its knee pads, against simplan
// itself at 1e-5 s (as the reference did), and a contact-free flight, against CVODE, which also
// tells how accurate the 1e-5 s self-reference is.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "simplan/error.hpp"
#include "simulator/accuracy.hpp"

namespace simplan::cli {

namespace {

using accuracy::Row;
using accuracy::Table;

// What "similar" and "visibly different" mean here. Similar: within 0.01 rad (0.6 deg) RMS, joints
// and attitude, which no one sees in a played-back motion. Visibly different: some joint, or the
// root attitude, 0.05 rad (3 deg) off at some instant, which one does see.
constexpr double kSimilarRms = 0.01, kVisibleMax = 0.05;

bool similar(const Row& r) {
  return r.is_reference ||
         (!r.diverged && r.errors.rms_joint < kSimilarRms && r.errors.rms_attitude < kSimilarRms);
}
bool visible(const Row& r) {
  return !r.is_reference && (r.diverged || !(r.errors.max_joint <= kVisibleMax && r.errors.max_attitude <= kVisibleMax));
}

nlohmann::ordered_json toJson(const Table& t) {
  nlohmann::ordered_json j;
  j["scenario"] = t.scenario;
  j["reference"] = t.reference;
  j["reference_wall_s"] = t.reference_wall;
  j["reference_steps"] = t.reference_steps;
  if (t.reference_rhs_evals) j["reference_rhs_evals"] = t.reference_rhs_evals;
  for (const Row& r : t.rows) {
    nlohmann::ordered_json row;
    row["dt"] = r.dt;
    row["is_reference"] = r.is_reference;
    row["diverged"] = r.diverged;
    row["rms_joint_rad"] = jsonNumber(r.errors.rms_joint);
    row["rms_attitude_rad"] = jsonNumber(r.errors.rms_attitude);
    row["max_joint_rad"] = jsonNumber(r.errors.max_joint);
    row["max_attitude_rad"] = jsonNumber(r.errors.max_attitude);
    row["wall_s"] = r.wall;
    row["steps"] = r.steps;
    row["clamped_steps"] = r.clamped_steps;
    j["rows"].push_back(row);
  }
  return j;
}

void print(const Table& t, const std::string& setup) {
  std::printf("%s: %s\n  reference: %s (%ld steps", t.scenario.c_str(), setup.c_str(), t.reference.c_str(),
              t.reference_steps);
  if (t.reference_rhs_evals) std::printf(", %ld RHS evaluations", t.reference_rhs_evals);
  std::printf(", %.2f s wall)\n", t.reference_wall);
  std::printf("  %8s  %15s  %18s  %15s  %18s  %8s  %s\n", "dt [s]", "RMS joint [rad]", "RMS attitude [rad]",
              "max joint [rad]", "max attitude [rad]", "wall [s]", "note");
  for (const Row& r : t.rows) {
    std::printf("  %8.0e  ", r.dt);
    if (r.is_reference)
      std::printf("%15s  %18s  %15s  %18s", "reference", "", "", "");
    else if (r.diverged)
      std::printf("%15s  %18s  %15s  %18s", "diverged", "", "", "");
    else
      std::printf("%15.3e  %18.3e  %15.3e  %18.3e", r.errors.rms_joint, r.errors.rms_attitude, r.errors.max_joint,
                  r.errors.max_attitude);
    std::printf("  %8.3f", r.wall);
    if (r.diverged) std::printf("  blew up after %ld steps (%.3f s)", r.steps, r.steps * r.dt);
    if (r.clamped_steps) std::printf("  %ld steps with a torque at its limit", r.clamped_steps);
    std::printf("\n");
  }
}

// Where the contact runs stop being similar and start being visibly different, against the
// reference's finding; the rows are in increasing dt.
std::string conclusion(const Table& contact) {
  double similar_up_to = 0, visible_from = 0, diverged_from = 0;
  bool similar_at_1ms = false, visible_above_2ms = false, seen_above_2ms = false;
  bool still_similar = true;
  for (const Row& r : contact.rows) {
    still_similar = still_similar && similar(r);
    if (still_similar) similar_up_to = r.dt;
    if (visible(r) && !visible_from) visible_from = r.dt;
    if (r.diverged && !diverged_from) diverged_from = r.dt;
    if (std::abs(r.dt - 1e-3) < 1e-12) similar_at_1ms = similar(r);
    if (r.dt > 2e-3 * (1 + 1e-9) && !seen_above_2ms) seen_above_2ms = true, visible_above_2ms = visible(r);
  }
  char tail[96] = "";
  if (visible_from && diverged_from)
    std::snprintf(tail, sizeof tail, " (diverging from %g s)", diverged_from);
  char vis[256];  // room for the longest tail
  if (visible_from)
    std::snprintf(vis, sizeof vis, "from dt = %g s some joint or the root attitude is more than %.2g rad off at some instant%s",
                  visible_from, kVisibleMax, tail);
  else
    std::snprintf(vis, sizeof vis, "no run is more than %.2g rad off at any instant", kVisibleMax);
  const bool agrees = similar_at_1ms && visible_above_2ms;
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "conclusion: with knee contact, every run up to dt = %g s stays within %.2g rad RMS of the 1e-5 s run, "
                "and %s; %s the reference's Fig. 4 (similar below 1 ms, visibly different above 2 ms).",
                similar_up_to, kSimilarRms, vis, agrees ? "as in" : "unlike");
  return buf;
}

// What the flight says about the simulator's order and about the 1e-5 s run as a reference.
std::string flightNote(const Table& flight) {
  const Row *ms = nullptr, *tenth = nullptr, *tiny = nullptr;
  for (const Row& r : flight.rows) {
    if (std::abs(r.dt - 1e-3) < 1e-12) ms = &r;
    if (std::abs(r.dt - 1e-4) < 1e-13) tenth = &r;
    if (std::abs(r.dt - 1e-5) < 1e-14) tiny = &r;
  }
  if (!ms || !tenth || !tiny) return "";
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "without contact, simplan's error against CVODE shrinks %.1f-fold from 1 ms to 0.1 ms (first order: 10), "
                "and the 1e-5 s run is within %.1e rad of CVODE (max over joints, attitude and time).",
                ms->errors.rms_joint / tenth->errors.rms_joint,
                std::max(tiny->errors.max_joint, tiny->errors.max_attitude));
  return buf;
}

}  // namespace

int runBenchAccuracy(const BenchAccuracyArgs& args) {
  const Model model = loadRobot(args.robot.robot, args.robot.options());
  if (args.duration < 0 || (args.duration > 0 && args.duration < 0.01))
    throw Error("", 0, "--duration", "must be at least 0.01 s");
  const std::vector<double> dts = accuracy::figure4TimeSteps();
  const double contact_s = args.duration > 0 ? args.duration : 2.0;
  const double flight_s = args.duration > 0 ? args.duration : 1.0;

  const accuracy::Scenario contact = accuracy::kneeContactScenario(model, contact_s);
  const Table ct = accuracy::againstSimplan(contact, dts, 1e-5);
  const accuracy::Scenario flight = accuracy::smoothFlightScenario(model, flight_s);
  const Table ft = accuracy::againstCvode(flight, dts);
  const std::string concl = conclusion(ct), note = flightNote(ft);

  if (args.json) {
    nlohmann::ordered_json j;
    j["robot"] = model.name;
    j["dof"] = model.nj();
    j["vertices"] = model.nvertex();
    j["joint_metric"] = "RMS over samples every 10 ms of the RMS over joints";
    j["attitude_metric"] = "RMS over samples every 10 ms of the angle of R_ref^T R";
    j["knee_contact"] = toJson(ct);
    j["knee_contact"]["duration_s"] = contact_s;
    j["smooth_flight"] = toJson(ft);
    j["smooth_flight"]["duration_s"] = flight_s;
    j["conclusion"] = concl;
    j["flight_note"] = note;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf("robot %s: %d DoF, %d contact vertices; errors sampled every 10 ms, joint error = RMS over joints, "
              "attitude error = angle of R_ref^T R\n\n",
              model.name.c_str(), model.nj(), model.nvertex());
  char setup[256];
  std::snprintf(setup, sizeof setup,
                "`stand` 0.15 m above flat ground, folding into `kneel` (chest 0.25 rad back) in 0.2 s, lands "
                "on knees and toes at 0.3 s; %.3g s",
                contact_s);
  print(ct, setup);
  std::snprintf(setup, sizeof setup, "free fall and a slow tumble, joints tracking 0.2 rad sinusoids; %.3g s, no contact",
                flight_s);
  std::printf("\n");
  print(ft, setup);
  std::printf("\n%s\n%s\n", note.c_str(), concl.c_str());
  return 0;
}

}  // namespace simplan::cli
