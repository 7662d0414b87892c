// Forward dynamics at one state, for checking simplan against any other library by hand.
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"

namespace simplan::cli {

namespace {

using json = nlohmann::json;

std::vector<double> vec3(const json& j, const std::string& file, const std::string& key, size_t n) {
  if (!j.is_array() || j.size() != n) throw Error(file, 0, key, "expected an array of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (const auto& x : j) {
    if (!x.is_number()) throw Error(file, 0, key, "expected numbers");
    out.push_back(x.get<double>());
  }
  return out;
}

void readJointMap(const json& j, const Model& model, const std::string& file, const std::string& key, VecX& out,
                  bool velocity) {
  if (!j.is_object()) throw Error(file, 0, key, "expected an object {joint: value}");
  for (const auto& [name, value] : j.items()) {
    const int ji = model.jointIndex(name);
    if (ji < 0) throw Error(file, 0, key + "." + name, "no moving joint of that name in " + model.name);
    if (!value.is_number()) throw Error(file, 0, key + "." + name, "expected a number");
    const Joint& jt = model.joints[ji];
    out[velocity ? jt.v_index : jt.q_index] = value.get<double>();
  }
}

}  // namespace

int runFd(const FdArgs& args) {
  const Model model = loadRobot(args.robot.robot, args.robot.options());
  const std::string& file = args.state_file;
  std::ifstream in(file);
  if (!in) throw Error(file, 0, "", "cannot open file");
  json state;
  try {
    state = json::parse(in);
  } catch (const json::parse_error& e) {
    throw Error(file, 0, "", std::string("malformed JSON: ") + e.what());
  }
  if (!state.is_object()) throw Error(file, 0, "", "expected a JSON object");

  VecX q = model.neutral(), v = VecX::Zero(model.nv), tau = VecX::Zero(model.nv);
  for (const auto& [key, value] : state.items()) {
    if (key == "q") {
      readJointMap(value, model, file, key, q, false);
    } else if (key == "v") {
      readJointMap(value, model, file, key, v, true);
    } else if (key == "tau") {
      readJointMap(value, model, file, key, tau, true);
    } else if (key == "base") {
      if (!model.floating_base) throw Error(file, 0, "base", "the robot has a fixed base");
      if (!value.is_object()) throw Error(file, 0, "base", "expected an object");
      for (const auto& [bk, bv] : value.items()) {
        const std::string k = "base." + bk;
        if (bk == "position") {
          const auto p = vec3(bv, file, k, 3);
          q.head<3>() = Vec3(p[0], p[1], p[2]);
        } else if (bk == "quaternion_wxyz") {
          const auto w = vec3(bv, file, k, 4);
          Eigen::Quaterniond quat(w[0], w[1], w[2], w[3]);
          if (!(quat.norm() > 1e-9)) throw Error(file, 0, k, "zero quaternion");
          quat.normalize();
          q.segment<4>(3) = quat.coeffs();  // x y z w
        } else if (bk == "linear_velocity") {
          const auto l = vec3(bv, file, k, 3);
          v.head<3>() = Vec3(l[0], l[1], l[2]);
        } else if (bk == "angular_velocity") {
          const auto a = vec3(bv, file, k, 3);
          v.segment<3>(3) = Vec3(a[0], a[1], a[2]);
        } else {
          throw Error(file, 0, k,
                      "unknown key (expected position, quaternion_wxyz, linear_velocity, angular_velocity)");
        }
      }
    } else {
      throw Error(file, 0, key, "unknown key (expected q, v, tau, base)");
    }
  }

  // Viscous joint damping from the overlay acts as a joint torque; armature is inside aba.
  for (const Joint& jt : model.joints) tau[jt.v_index] -= jt.damping * v[jt.v_index];

  Data data(model);
  const VecX& qdd = aba(model, data, q, v, tau);

  nlohmann::ordered_json out;
  nlohmann::ordered_json joints = nlohmann::ordered_json::object();
  for (const Joint& jt : model.joints) joints[jt.name] = qdd[jt.v_index];
  out["qdd"] = joints;
  if (model.floating_base) {
    const Mat3 R = data.oMj[0].R;  // the root joint frame is the root frame
    const Vec3 dv = qdd.head<3>(), dw = qdd.segment<3>(3);
    const Vec3 w = v.segment<3>(3), lin = v.head<3>();
    // Classical acceleration of the root origin in the world: d/dt (R v) = R (dv + w x v).
    const Vec3 acc_world = R * (dv + w.cross(lin));
    out["base"] = {{"linear_acceleration_root", {dv.x(), dv.y(), dv.z()}},
                   {"angular_acceleration_root", {dw.x(), dw.y(), dw.z()}},
                   {"origin_acceleration_world", {acc_world.x(), acc_world.y(), acc_world.z()}}};
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace simplan::cli
