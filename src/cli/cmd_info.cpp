#include <algorithm>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "simplan/dynamics.hpp"

namespace simplan::cli {

int runInfo(const InfoArgs& args) {
  const Model model = loadRobot(args.robot.robot, args.robot.options());
  Data data(model);
  const Vec3 com = centerOfMass(model, data, model.neutral());

  std::vector<int> per_frame(model.frames.size(), 0);
  for (int v = 0; v < model.nvertex(); ++v) ++per_frame[model.vertex_frame[v]];
  // What geometry.max_vertices did: the vertices the geometry gave, the links it reduced, and how far
  // inside the full hull the reduced one may lie.
  int from_geometry = 0, reduced_links = 0;
  double coverage = 0;
  std::string coarsest;
  for (size_t f = 0; f < model.frames.size(); ++f) {
    const Frame& fr = model.frames[f];
    from_geometry += fr.geometry_vertices;
    if (fr.geometry_vertices > per_frame[f]) ++reduced_links;
    if (fr.decimation_coverage > coverage) coverage = fr.decimation_coverage, coarsest = fr.name;
  }

  if (args.json) {
    nlohmann::ordered_json j;
    j["robot"] = model.name;
    j["urdf"] = model.urdf_path;
    j["overlay"] = model.overlay_path;
    j["floating_base"] = model.floating_base;
    j["links"] = model.urdf.links;
    j["joints_by_type"] = model.urdf.joints_by_type;
    j["mimic_joints"] = model.urdf.mimic_joints;
    j["dof"] = model.nj();
    j["nq"] = model.nq;
    j["nv"] = model.nv;
    j["bodies"] = model.nbody();
    j["total_mass"] = model.totalMass();
    j["urdf_total_mass"] = model.urdf.total_mass;
    j["com"] = {com.x(), com.y(), com.z()};
    j["vertices"] = model.nvertex();
    j["vertices_from_geometry"] = from_geometry;
    j["links_reduced"] = reduced_links;
    j["reduction_coverage_m"] = coverage;
    j["reduction_coarsest_link"] = coarsest;
    j["vertex_spacing"] = model.vertex_spacing;
    nlohmann::ordered_json links = nlohmann::ordered_json::object();
    nlohmann::ordered_json from = nlohmann::ordered_json::object();
    for (size_t f = 0; f < model.frames.size(); ++f) {
      links[model.frames[f].name] = per_frame[f];
      from[model.frames[f].name] = model.frames[f].geometry_vertices;
    }
    j["vertices_per_link"] = links;
    j["vertices_per_link_from_geometry"] = from;
    j["warnings"] = model.warnings;
    std::cout << j.dump(2) << "\n";
    return 0;
  }

  std::cout << std::fixed << std::setprecision(4);
  std::cout << "robot        " << model.name << "\n"
            << "urdf         " << model.urdf_path << "\n";
  if (!model.overlay_path.empty()) std::cout << "overlay      " << model.overlay_path << "\n";
  std::cout << "base         " << (model.floating_base ? "floating (6-DoF free joint)" : "fixed") << "\n"
            << "links        " << model.urdf.links << " (" << model.nbody()
            << " rigid bodies after merging fixed joints)\n"
            << "joints      ";
  for (const auto& [type, n] : model.urdf.joints_by_type) std::cout << " " << type << " " << n;
  if (model.urdf.mimic_joints) std::cout << " (mimic " << model.urdf.mimic_joints << ")";
  std::cout << "\n"
            << "DoF          " << model.nj() << " (nq " << model.nq << ", nv " << model.nv << ")\n"
            << "total mass   " << model.totalMass() << " kg\n"
            << "CoM          " << com.x() << " " << com.y() << " " << com.z()
            << " m (neutral posture, root at the origin)\n"
            << "vertices     " << model.nvertex() << " (primitive spacing " << model.vertex_spacing << " m)\n";
  if (reduced_links)
    std::cout << "             " << from_geometry << " before max_vertices, which reduced " << reduced_links
              << " links; a dropped vertex lies at most " << std::setprecision(1) << 1000 * coverage
              << " mm from the kept ones (" << coarsest << ")\n"
              << std::setprecision(4);
  std::cout << "\n  " << std::left << std::setw(32) << "link" << std::right << std::setw(10) << "vertices";
  if (reduced_links) std::cout << std::setw(10) << "of";
  std::cout << std::setw(12) << "mass [kg]" << "  body\n";
  std::vector<double> frame_mass(model.frames.size(), 0.0);
  for (size_t f = 0; f < model.frames.size(); ++f) {
    const Frame& fr = model.frames[f];
    const bool is_body_frame = model.bodies[fr.body].name == fr.name;
    std::cout << "  " << std::left << std::setw(32) << fr.name << std::right << std::setw(10) << per_frame[f];
    if (reduced_links) std::cout << std::setw(10) << fr.geometry_vertices;
    if (is_body_frame)
      std::cout << std::setw(12) << model.bodies[fr.body].mass << "  " << fr.body;
    else
      std::cout << std::setw(12) << "-" << "  " << fr.body << " (merged into " << model.bodies[fr.body].name << ")";
    std::cout << "\n";
  }
  if (!model.warnings.empty()) {
    std::cout << "\nwarnings (" << model.warnings.size() << ")\n";
    for (const auto& w : model.warnings) std::cout << "  warning: " << w << "\n";
  }
  return 0;
}

}  // namespace simplan::cli
