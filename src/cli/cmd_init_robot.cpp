// simplan init-robot: a commented robot overlay for a bare URDF, checked by simulating it. The
// guesses come from simplan::init (mirror pairs, feet, gains); this file writes them with what each
// was based on, simulates the written overlay holding its `stand` posture, raises the gains until it
// stands (at most three doublings), and moves the file into place only then, or with the failure
// said at its top.
#include <algorithm>
#include <optional>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/commands.hpp"
#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"
#include "simplan/init_robot.hpp"
#include "simplan/objective.hpp"
#include "simplan/recording.hpp"
#include "simplan/settle.hpp"
#include "simplan/simulator.hpp"

namespace simplan::cli {

namespace {

namespace fs = std::filesystem;

std::string num(double v, int digits = 3) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

// Whether a name may stand as a glob for itself.
bool plainName(const std::string& s) { return s.find_first_of("*?[]{}:#,\"'") == std::string::npos; }

struct StandCheck {
  bool stands = false;
  std::string what;
};

// Holds `stand` for `seconds` on flat ground from its lowest vertex on the ground. Stands: finite,
// the root no lower than 80% of its start height and tilted less than 0.3 rad from its start.
StandCheck checkStand(const Model& m, double seconds) {
  StandCheck c;
  const VecX stand = m.postures.count("stand") ? m.postures.at("stand") : VecX(VecX::Zero(m.nj()));
  const VecX q0 = configurationOnGround(m, stand);
  const Simulator sim(m, Environment::flatGround());
  SimData d(sim);
  reset(sim, d, q0, VecX::Zero(m.nv));
  const long n = std::lround(seconds / sim.options().dt);
  // The centre of mass's height, not the root's: a root frame may lie anywhere, even below the soles.
  Data fk(m);
  const double h0 = centerOfMass(m, fk, q0).z();
  double worst_tilt = 0, lowest = h0;
  const Mat3 R0 = rootPose(q0).R;
  for (long k = 0; k < n; ++k) {
    step(sim, d, stand);
    if (!d.q.allFinite()) {
      c.what = "the state turned non-finite after " + num(k * sim.options().dt) + " s";
      return c;
    }
    const Mat3 R = rootPose(d.q).R;
    worst_tilt = std::max(worst_tilt, std::acos(std::clamp((R0 * Vec3::UnitZ()).dot(R * Vec3::UnitZ()), -1.0, 1.0)));
    lowest = std::min(lowest, centerOfMass(m, fk, d.q).z());
  }
  c.stands = lowest >= 0.8 * h0 && worst_tilt < 0.3;
  // A robot that holds but still sways is said so: a problem's goal.root.relative_to_start refuses
  // a start posture that is not at rest.
  const double speed = d.v.head<3>().norm();
  c.what = "over " + num(seconds) + " s of PD hold the centre of mass sank to " + num(100 * lowest / h0) +
           "% of its start height and the root tilted at most " + num(worst_tilt, 2) + " rad; at the end the root " +
           (speed > kRestSpeed ? "still moved at " + num(speed, 2) + " m/s (swaying, not at rest)" : "was at rest");
  return c;
}

// What the servo bound came to: stable below 4 (init::GainOptions), held at 2 where kd allows.
std::string servoCheck(const init::ServoGains& g) {
  const std::string at = "under explicit PD at " + num(1e3 * g.dt) + " ms the gains' largest mode is " + num(g.servo_mode, 3);
  return g.servo_mode < 4 ? "Servos: " + at + " of the bound 4 (stable)"
                          : "SERVOS NOT STABLE " + at + " of the bound 4, kp alone past it; lower kp, or give the servos' armature (--armature)";
}

struct Guesses {
  std::vector<init::MirrorPair> mirror;
  init::Feet feet;
  init::ServoGains gains;
  double gain_factor = 0;
  bool drop_mirror = false;
  std::string mirror_error;
  std::optional<int> max_vertices;
  StandCheck stand;
};

std::string overlayText(const Model& m, const InitRobotArgs& args, const Guesses& g, const fs::path& out) {
  std::ostringstream y;
  const fs::path dir = fs::absolute(out).parent_path();
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  y << "# " << m.name << ": robot overlay written by `simplan init-robot` on " << date
    << " (format: docs/robot-overlay.md).\n"
    << "# Every value is a guess, and the comment beside it says what it was based on. Check them.\n";
  if (m.floating_base)
    y << (g.stand.stands ? "# Checked: holding `stand` on flat ground, " : "# NOT STANDING: ") << g.stand.what << ".\n";
  if (!g.gains.joints.empty()) y << "# " << servoCheck(g.gains) << ".\n";
  y << "urdf: " << fs::relative(fs::absolute(args.robot.robot), dir).string() << "\n";
  if (!args.robot.package_paths.empty()) {
    y << "package_paths:\n";
    LoadOptions o = args.robot.options();
    for (const auto& [name, path] : o.package_paths)
      y << "  " << name << ": " << fs::relative(fs::absolute(path), dir).string() << "\n";
  }
  int most = 0;
  std::string densest;
  for (const Frame& f : m.frames)
    if (f.geometry_vertices > most) most = f.geometry_vertices, densest = f.name;
  if (g.max_vertices) {
    y << "\ngeometry:\n  max_vertices: " << *g.max_vertices << "    # the collision geometry gives "
      << m.nvertex() << " contact vertices, up to " << most << " on " << densest
      << "; each costs time in every step\n";
  }

  y << "\n# kp = max(" << num(g.gain_factor) << " m g l, I (2 pi 5 Hz)^2), kd = 2 sqrt(kp I) (critically damped):\n"
    << "# m g l is the gravity torque per radian the joint meets standing (a leg joint carries the robot\n"
    << "# above it, any other joint its own subtree), I its joint-space inertia at the zero posture;\n"
    << "# kd damps I and, on a leg, the inertia of the part it carries standing (m r^2, 'carried'),\n"
    << "# but is held where servos closing their loops every " << num(1e3 * g.gains.dt) << " ms stay stable with half a margin\n"
    << "# (the largest generalized eigenvalue of (dt^2 Kp + 2 dt Kd, M) at most 2; I free is the inertia\n"
    << "# a joint meets with every other joint and the root free; 'held from' gives the kd it wanted):\n"
    << "# MuJoCo's PD and a real servo are explicit at dt, and past the bound they chatter and fall.\n"
    << (args.armature > 0
            ? "# armature: URDF has no field for it; " + num(args.armature) +
                  " kg m^2 (--armature) on every joint without one, the servos' reflected rotor inertia.\n"
            : std::string("# armature: URDF has no field for it; 0.01 kg m^2 per 30 kg of robot stands in for a servo's\n"
                          "# reflected rotor inertia (a 1e-5 kg m^2 rotor geared 30:1) and keeps light links (hands) stable\n"
                          "# against contact sized for the robot's weight. Put your servos' own values (--armature):\n"
                          "# the servo bound on kd grows with them.\n"))
    << "joints:\n";
  for (int j = 0; j < m.nj(); ++j) {
    const Joint& jt = m.joints[j];
    const init::Gains& G = g.gains.joints[j];
    y << "  " << (plainName(jt.name) ? jt.name : "\"" + jt.name + "\"") << ": {"
      << (G.armature > 0 ? "armature: " + num(G.armature) + ", " : std::string()) << "kp: " << num(G.kp, 4)
      << ", kd: " << num(G.kd, 3) << "}    # " << (G.on_leg ? "leg, " : "") << "m g l " << num(G.gravity_stiffness)
      << ", I " << num(G.inertia) << (G.carried_inertia > 0 ? ", carried " + num(G.carried_inertia) : std::string())
      << (G.kd < G.kd_wanted ? ", kd held from " + num(G.kd_wanted, 3) + " (I free " + num(G.free_inertia) + ")" : std::string())
      << (std::isfinite(jt.effort_limit) ? ", effort limit " + num(jt.effort_limit) : "")
      << "\n";
  }

  if (g.drop_mirror || g.mirror.empty()) {
    y << "\n# mirror: " << (g.mirror.empty() ? "no left/right joint names found" : "left out: " + g.mirror_error)
      << "; symmetric postures need it\n";
  } else {
    y << "\n# left/right pairs from the names (l/r, left/right, L/R); signs follow from the axes\nmirror:\n";
    for (const auto& p : g.mirror) y << "  - [" << p.left << ", " << p.right << "]\n";
  }

  if (g.feet.left >= 0)
    y << "\nfeet: {left: " << m.frames[g.feet.left].name << ", right: " << m.frames[g.feet.right].name << "}    # "
      << g.feet.why << "\n";
  else
    y << "\n# feet: undecided: " << g.feet.why << "\n";

  // Patch law: a link is as stiff however many of its vertices touch, so the values hold for mesh and
  // primitive geometry alike. Each foot carries half the weight and sinks 2 mm; critically damped.
  const double half = 0.5 * m.totalMass() * m.gravity.norm();
  const double kp = half / 0.002, kd = 2 * std::sqrt(kp * 0.5 * m.totalMass());
  y << "\n# per link (law: patch): standing, each foot carries half of " << num(m.totalMass()) << " kg and sinks 2 mm;\n"
    << "# kd critically damps that. mu: a rubber sole on a hard floor.\n"
    << "contact:\n  law: patch\n  default: {kp: " << num(kp, 3) << ", kd: " << num(kd, 3) << ", kp_h: " << num(kp, 3)
    << ", kd_h: " << num(kd, 3) << ", mu: 0.8}\n";

  y << "\n# collision: environment_links default to every link off the legs (the chains root -> feet)\n";

  y << "\npostures:\n  stand: {}    # the zero posture";
  if (m.floating_base) y << (g.stand.stands ? ", checked: it stands" : ", which does NOT stand: give one that does");
  y << "\n";
  return y.str();
}

}  // namespace

int runInitRobot(const InitRobotArgs& args) {
  const fs::path out = args.out;
  if (out.extension() != ".yaml") throw Error(args.out, 0, "--out", "must name a .yaml file");
  LoadOptions bare = args.robot.options();
  bare.bare = true;
  const Model m = loadRobot(args.robot.robot, bare);
  auto say = [&](const std::string& s) { std::cerr << "init-robot: " << s << "\n"; };
  say(m.name + ": " + std::to_string(m.nj()) + " moving joints, " + num(m.totalMass()) + " kg, " +
      std::to_string(m.nvertex()) + " contact vertices");

  Guesses g;
  if (args.robot.max_vertices) g.max_vertices = args.robot.max_vertices;
  else if (m.nvertex() > 4000) g.max_vertices = 64;
  if (g.max_vertices) say("geometry: max_vertices " + std::to_string(*g.max_vertices) + " (from " + std::to_string(m.nvertex()) + " vertices)");
  g.mirror = init::mirrorPairsByName(m);
  say("mirror: " + std::to_string(g.mirror.size()) + " left/right pairs from the joint names");
  g.feet = init::findFeet(m);
  say(g.feet.left >= 0 ? "feet: " + m.frames[g.feet.left].name + ", " + m.frames[g.feet.right].name + " (" + g.feet.why + ")"
                       : "feet: undecided (" + g.feet.why + ")");

  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  const fs::path trial = out.string() + ".trial.yaml";
  for (int attempt = 0; attempt < 4; ++attempt) {
    init::GainOptions o;
    o.factor *= std::pow(2.0, attempt);
    o.armature = args.armature;
    g.gain_factor = o.factor;
    g.gains = init::servoGains(m, g.feet, o);
    writeFileAtomically(trial.string(), overlayText(m, args, g, out));
    Model fitted;
    try {
      fitted = loadRobot(trial.string(), args.robot.options());
    } catch (const Error& e) {
      const std::string what = e.what();
      if (g.drop_mirror || what.find("mirror") == std::string::npos) throw;
      // The names paired joints whose axes or placement are not mirror images: say so, go without.
      g.drop_mirror = true;
      const auto key = what.find("'mirror': ");
      g.mirror_error = key == std::string::npos ? what : what.substr(key + 10);
      say("mirror: left out, the loader refused it: " + g.mirror_error);
      --attempt;
      continue;
    }
    if (!m.floating_base) {
      say("fixed base: no standing check");
      break;
    }
    if (fitted.nvertex() == 0) {
      g.stand.what = "the robot has no contact vertices, so nothing of it meets the ground (collision geometry missing?)";
      say("no standing check: " + g.stand.what);
      break;
    }
    g.stand = checkStand(fitted, args.seconds);
    say("gains at " + num(o.factor) + " m g l: " + (g.stand.stands ? "stands" : "does not stand") + "; " + g.stand.what);
    if (!g.gains.joints.empty()) say(servoCheck(g.gains));
    if (g.stand.stands) break;
  }
  writeFileAtomically(trial.string(), overlayText(m, args, g, out));
  fs::rename(trial, out);
  say("wrote " + out.string() + (g.stand.stands || !m.floating_base ? "" : " (it does NOT stand: see its first lines)"));
  return g.stand.stands || !m.floating_base ? 0 : 1;
}

}  // namespace simplan::cli
