#include "simplan/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>

#include "render/png.hpp"
#include "render/raster.hpp"
#include "simplan/dynamics.hpp"
#include "simplan/error.hpp"
#include "simplan/problem.hpp"
#include "simplan/recording.hpp"
#include "simplan/robot_loader.hpp"
#include "simplan/run_folder.hpp"

namespace simplan {

namespace render {
// The page template (src/render/viewer.html), compiled in by CMake so that the binary needs no
// source tree at run time.
extern const char* const kViewerHtml;
}  // namespace render

namespace {

namespace fs = std::filesystem;
using render::Canvas;
using render::Rgb;

// The robot, its environment and its motion, posed on demand.
struct Motion {
  Model model;
  Problem problem;
  CsvTable table;
  std::string problem_path;
  std::string run_dir;

  Motion(const std::string& run, const std::string& problem_override)
      : problem_path(runProblemPath(run, problem_override)), run_dir(run) {
    model = loadRobot(robotPathOf(problem_path), {});
    problem = readProblem(problem_path, model);
    table = readCsvTable((fs::path(run) / "best_trajectory.csv").string());
    if (table.rows() == 0) throw Error(table.path, 0, "", "no rows: nothing to draw");
  }
};

// World poses of every body at one row, and the world positions of every contact vertex.
struct Posed {
  std::vector<Pose> body;      // (nbody)
  std::vector<Vec3> vertex;    // (nvertex)
  std::vector<double> depth;   // (nvertex) below the environment's surface; > 0 touching
};

// How deep x is inside the environment's solids (negative: outside, by at least that much).
double depthInside(const Environment& env, const Vec3& x) {
  double d = -std::numeric_limits<double>::infinity();
  for (const Plane& p : env.planes) d = std::max(d, p.offset - p.normal.dot(x));
  for (const StaticBox& b : env.boxes) {
    const Vec3 local = b.pose.R.transpose() * (x - b.pose.p);
    d = std::max(d, (b.half_extents - local.cwiseAbs()).minCoeff());
  }
  return d;
}

Posed pose(const Motion& m, const TrajectoryPoses& poses, Data& data, size_t row) {
  forwardKinematics(m.model, data, poses.configuration(row));
  Posed p;
  p.body = data.oMb;
  p.vertex.resize(m.model.nvertex());
  p.depth.resize(m.model.nvertex());
  for (int v = 0; v < m.model.nvertex(); ++v) {
    p.vertex[v] = data.oMb[m.model.vertex_body[v]] * m.model.vertices[v];
    p.depth[v] = depthInside(m.problem.environment, p.vertex[v]);
  }
  return p;
}

// The row whose time is nearest t.
size_t rowAt(const CsvTable& t, int time_col, double time) {
  size_t best = 0;
  double err = std::numeric_limits<double>::infinity();
  for (size_t r = 0; r < t.rows(); ++r) {
    const double e = std::abs(t.at(r, time_col) - time);
    if (e < err) err = e, best = r;
  }
  return best;
}

Rgb bodyColor(const std::string& name) {
  // Left blue, right orange, the rest grey: the sides are what one looks for in a knee motion.
  if (name.rfind("l_", 0) == 0 || name.rfind("left", 0) == 0) return {118, 150, 196};
  if (name.rfind("r_", 0) == 0 || name.rfind("right", 0) == 0) return {214, 150, 112};
  return {176, 178, 184};
}

Rgb shade(Rgb c, double k) {
  auto s = [k](std::uint8_t x) { return static_cast<std::uint8_t>(std::clamp(std::lround(x * k), 0L, 255L)); };
  return {s(c.r), s(c.g), s(c.b)};
}

// Orthographic camera: e points from the scene toward the viewer.
struct Camera {
  Vec3 e, right, up, center;
  double scale = 1, cx = 0, cy = 0;  // pixels per metre, pixel of `center`
  Vec3 project(const Vec3& x) const {
    const Vec3 d = x - center;
    return Vec3(cx + scale * d.dot(right), cy - scale * d.dot(up), d.dot(e));
  }
};

Camera cameraFor(double azimuth_deg, double elevation_deg) {
  const double az = azimuth_deg * std::numbers::pi / 180, el = elevation_deg * std::numbers::pi / 180;
  Camera c;
  c.e = Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  c.right = Vec3::UnitZ().cross(c.e).normalized();
  c.up = c.e.cross(c.right);
  return c;
}

// A plane's patch near the robot, drawn per pixel where the camera's ray meets it: an orthographic
// view of a plane has no horizon, so the patch's edge shows where the ground ends.
void drawPlane(Canvas& cv, const Camera& cam, const Plane& p, const std::vector<Vec3>& near_points) {
  const Vec3 n = p.normal.normalized();
  const double ne = n.dot(cam.e);
  if (std::abs(ne) < 1e-6) return;
  const Vec3 t1 = (std::abs(n.z()) < 0.9 ? n.cross(Vec3::UnitZ()) : n.cross(Vec3::UnitX())).normalized();
  const Vec3 t2 = n.cross(t1);
  double lo1 = 1e300, hi1 = -1e300, lo2 = 1e300, hi2 = -1e300;
  for (const Vec3& x : near_points) {
    lo1 = std::min(lo1, x.dot(t1)), hi1 = std::max(hi1, x.dot(t1));
    lo2 = std::min(lo2, x.dot(t2)), hi2 = std::max(hi2, x.dot(t2));
  }
  const double margin = 0.5, tile = 0.2;
  lo1 -= margin, hi1 += margin, lo2 -= margin, hi2 += margin;
  for (int y = 0; y < cv.height(); ++y)
    for (int x = 0; x < cv.width(); ++x) {
      const double u = (x + 0.5 - cam.cx) / cam.scale, v = (cam.cy - y - 0.5) / cam.scale;
      const Vec3 s = cam.center + u * cam.right + v * cam.up;
      const double t = (p.offset - n.dot(s)) / ne;
      const Vec3 w = s + t * cam.e;
      const double a = w.dot(t1), b = w.dot(t2);
      if (!(a >= lo1 && a <= hi1 && b >= lo2 && b <= hi2) || std::abs(a) > 1e6 || std::abs(b) > 1e6) continue;
      const bool dark = (static_cast<long>(std::floor(a / tile)) + static_cast<long>(std::floor(b / tile))) & 1;
      cv.plot(x, y, static_cast<float>(t), dark ? Rgb{210, 210, 200} : Rgb{228, 228, 219});
    }
}

void drawConvex(Canvas& cv, const Camera& cam, const std::vector<Vec3>& world,
                const std::vector<std::array<int, 3>>& faces, Rgb color, const Vec3& light) {
  std::vector<Vec3> s(world.size());
  for (size_t i = 0; i < world.size(); ++i) s[i] = cam.project(world[i]);
  for (const auto& f : faces) {
    const Vec3 nrm = (world[f[1]] - world[f[0]]).cross(world[f[2]] - world[f[0]]);
    if (nrm.squaredNorm() < 1e-20 || nrm.dot(cam.e) <= 0) continue;  // back face of a closed hull
    const double lambert = std::max(0.0, nrm.normalized().dot(light));
    cv.triangle(s[f[0]].data(), s[f[1]].data(), s[f[2]].data(), shade(color, 0.45 + 0.6 * lambert));
  }
}

// The 12 triangles of a static box, outward-wound.
void drawBox(Canvas& cv, const Camera& cam, const StaticBox& b, const Vec3& light) {
  std::vector<Vec3> corners;
  for (int k = 0; k < 8; ++k) {
    const Vec3 l((k & 1 ? 1 : -1) * b.half_extents.x(), (k & 2 ? 1 : -1) * b.half_extents.y(),
                 (k & 4 ? 1 : -1) * b.half_extents.z());
    corners.push_back(b.pose * l);
  }
  const std::vector<std::array<int, 3>> faces{{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                              {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  drawConvex(cv, cam, corners, faces, Rgb{160, 150, 130}, light);
}

std::string timeLabel(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "t = %.2f s", t);
  return buf;
}

std::string writeStrip(const Motion& m, const TrajectoryPoses& poses, const std::vector<size_t>& rows,
                       const RenderOptions& o, const std::string& path) {
  constexpr int kSuper = 3;  // supersampling: anti-aliased edges from a rasterizer that has none
  Data data(m.model);
  std::vector<Posed> posed;
  for (size_t r : rows) posed.push_back(pose(m, poses, data, r));

  Camera cam = cameraFor(o.azimuth, o.elevation);
  // One camera for every panel, fitted to all of them, so that the panels show the motion's
  // translation as well as its postures.
  std::vector<Vec3> all;
  for (const Posed& p : posed)
    for (int b = 0; b < m.model.nbody(); ++b)
      for (const Vec3& v : m.model.bodies[b].hull.vertices) all.push_back(p.body[b] * v);
  if (all.empty())
    for (const Posed& p : posed) all.insert(all.end(), p.vertex.begin(), p.vertex.end());
  if (all.empty()) throw Error(m.model.urdf_path, 0, "", "the robot has no collision geometry to draw");
  double u0 = 1e300, u1 = -1e300, v0 = 1e300, v1 = -1e300;
  Vec3 lo = all.front(), hi = all.front();
  for (const Vec3& x : all) {
    u0 = std::min(u0, x.dot(cam.right)), u1 = std::max(u1, x.dot(cam.right));
    v0 = std::min(v0, x.dot(cam.up)), v1 = std::max(v1, x.dot(cam.up));
    lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  }
  const int W = o.panel_width * kSuper, H = o.panel_height * kSuper;
  const double label = 28.0 * kSuper, margin = 14.0 * kSuper;
  cam.center = Vec3::Zero();
  cam.scale = std::min((W - 2 * margin) / std::max(u1 - u0, 1e-3), (H - label - 2 * margin) / std::max(v1 - v0, 1e-3));
  cam.cx = W / 2.0 - cam.scale * (u0 + u1) / 2;
  cam.cy = label + margin + (H - label - 2 * margin) / 2.0 + cam.scale * (v0 + v1) / 2;
  const Vec3 light = (cam.e + 0.6 * cam.up - 0.4 * cam.right).normalized();
  // The ground patch spans the whole motion's footprint, the same in every panel.
  const std::vector<Vec3> footprint{lo, hi};

  const int gap = 2;
  const int K = static_cast<int>(rows.size());
  Canvas strip(K * o.panel_width + (K - 1) * gap, o.panel_height, Rgb{150, 150, 155});
  for (int k = 0; k < K; ++k) {
    const Posed& p = posed[k];
    Canvas cv(W, H, Rgb{246, 247, 250});
    for (const Plane& pl : m.problem.environment.planes) drawPlane(cv, cam, pl, footprint);
    for (const StaticBox& b : m.problem.environment.boxes) drawBox(cv, cam, b, light);
    for (int b = 0; b < m.model.nbody(); ++b) {
      const auto& hull = m.model.bodies[b].hull;
      std::vector<Vec3> world;
      for (const Vec3& v : hull.vertices) world.push_back(p.body[b] * v);
      if (!hull.faces.empty()) {
        drawConvex(cv, cam, world, hull.faces, bodyColor(m.model.bodies[b].name), light);
      } else {
        for (const Vec3& w : world) {
          const Vec3 s = cam.project(w);
          cv.disc(s.x(), s.y(), 1.5 * kSuper, bodyColor(m.model.bodies[b].name), Rgb{60, 60, 60}, 0);
        }
      }
    }
    // Contacting vertices over everything: a knee on the ground is often behind a shin.
    for (int v = 0; v < m.model.nvertex(); ++v)
      if (p.depth[v] > 0) {
        const Vec3 s = cam.project(p.vertex[v]);
        cv.disc(s.x(), s.y(), 2.6 * kSuper, Rgb{225, 30, 30}, Rgb{110, 0, 0}, 0.9 * kSuper);
      }
    Canvas small = cv.downsampled(kSuper);
    small.text(10, 10, timeLabel(poses.time(rows[k])), 2, Rgb{40, 40, 40});
    strip.blit(small, k * (o.panel_width + gap), 0);
  }
  writeFileAtomically(path, render::encodePng(strip.width(), strip.height(), strip.pixels()));
  return path;
}

// Fixed decimals, trailing zeros dropped: compact, and the same text for the same value.
void num(std::string& out, double x, int decimals) {
  if (!std::isfinite(x)) {
    out += "null";
    return;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  std::string s(buf);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  out += s;
}

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (c == '<') out += "\\u003c";  // never "</script>" inside the page's data block
    else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else out += c;
  }
  return out + "\"";
}

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

// The viewer's data: bodies' hulls, environment, and per frame the body poses, touching vertices
// and the feet's measured forces.
std::string viewerData(const Motion& m, const TrajectoryPoses& poses, const std::vector<size_t>& rows) {
  const Model& model = m.model;
  std::string s = "{\"robot\":" + jsonString(model.name) + ",\"problem\":" + jsonString(m.problem_path) +
                  ",\"run\":" + jsonString(m.run_dir) + ",\"bodies\":[";
  for (int b = 0; b < model.nbody(); ++b) {
    const Body& body = model.bodies[b];
    const Rgb c = bodyColor(body.name);
    if (b) s += ',';
    s += "{\"name\":" + jsonString(body.name) + ",\"color\":[" + std::to_string(c.r) + ',' + std::to_string(c.g) +
         ',' + std::to_string(c.b) + "],\"v\":[";
    for (size_t i = 0; i < body.hull.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        if (i || k) s += ',';
        num(s, body.hull.vertices[i][k], 4);
      }
    s += "],\"f\":[";
    for (size_t i = 0; i < body.hull.faces.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        if (i || k) s += ',';
        s += std::to_string(body.hull.faces[i][k]);
      }
    s += "]}";
  }
  s += "],\"foot_bodies\":[";
  for (int side = 0; side < 2; ++side) {
    const int frame = side == 0 ? model.left_foot : model.right_foot;
    if (side) s += ',';
    s += std::to_string(frame >= 0 ? model.frames[frame].body : -1);
  }
  s += "],\"planes\":[";
  for (size_t i = 0; i < m.problem.environment.planes.size(); ++i) {
    const Plane& p = m.problem.environment.planes[i];
    if (i) s += ',';
    s += '[';
    for (int k = 0; k < 3; ++k) num(s, p.normal[k], 6), s += ',';
    num(s, p.offset, 6);
    s += ']';
  }
  s += "],\"boxes\":[";
  for (size_t i = 0; i < m.problem.environment.boxes.size(); ++i) {
    const StaticBox& b = m.problem.environment.boxes[i];
    if (i) s += ',';
    s += "{\"R\":[";
    for (int k = 0; k < 9; ++k) {
      if (k) s += ',';
      num(s, b.pose.R(k / 3, k % 3), 6);
    }
    s += "],\"p\":[";
    for (int k = 0; k < 3; ++k) {
      if (k) s += ',';
      num(s, b.pose.p[k], 5);
    }
    s += "],\"h\":[";
    for (int k = 0; k < 3; ++k) {
      if (k) s += ',';
      num(s, b.half_extents[k], 5);
    }
    s += "]}";
  }
  s += "],\"frames\":[";
  Data data(model);
  const CsvTable& t = m.table;
  const int foot_frame[2] = {model.left_foot, model.right_foot};
  const char* foot_prefix[2] = {"lfoot_", "rfoot_"};
  int force_col[2][3];
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < 3; ++k) force_col[side][k] = t.column(std::string(foot_prefix[side]) + "f" + "xyz"[k]);
  const int sliding_col = t.column("sliding");
  for (size_t fi = 0; fi < rows.size(); ++fi) {
    const size_t row = rows[fi];
    const Posed p = pose(m, poses, data, row);
    if (fi) s += ',';
    s += "{\"t\":";
    num(s, poses.time(row), 4);
    s += ",\"x\":[";
    for (int b = 0; b < model.nbody(); ++b) {
      const Eigen::Quaterniond q(p.body[b].R);
      const double v[7] = {p.body[b].p.x(), p.body[b].p.y(), p.body[b].p.z(), q.x(), q.y(), q.z(), q.w()};
      for (int k = 0; k < 7; ++k) {
        if (b || k) s += ',';
        num(s, v[k], 5);
      }
    }
    // Touching vertices: world position and the spring part kp * depth of their normal force. The
    // recording keeps no per-vertex force; this is its main part (damping and friction left out).
    s += "],\"c\":[";
    bool first = true;
    for (int v = 0; v < model.nvertex(); ++v) {
      if (!(p.depth[v] > 0)) continue;
      const double kp = model.contact_groups.at(model.vertex_group[v]).params.kp;
      for (int k = 0; k < 3; ++k) {
        if (!first) s += ',';
        first = false;
        num(s, p.vertex[v][k], 4);
      }
      s += ',';
      num(s, kp * p.depth[v], 1);
      s += ',' + std::to_string(model.vertex_body[v]);
    }
    // Feet: the recorded contact force, in world axes, drawn at the foot's touching vertices' centroid.
    s += "],\"feet\":[";
    for (int side = 0; side < 2; ++side) {
      if (side) s += ',';
      if (foot_frame[side] < 0 || force_col[side][0] < 0 || force_col[side][1] < 0 || force_col[side][2] < 0) {
        s += "null";
        continue;
      }
      const Pose X = framePose(model, data, foot_frame[side]);
      const int body = model.frames[foot_frame[side]].body;
      Vec3 at = Vec3::Zero();
      int n = 0;
      for (int v = model.bodies[body].vertex_begin; v < model.bodies[body].vertex_end; ++v)
        if (p.depth[v] > 0) at += p.vertex[v], ++n;
      at = n ? Vec3(at / n) : X.p;
      const Vec3 f = X.R * Vec3(t.at(row, force_col[side][0]), t.at(row, force_col[side][1]), t.at(row, force_col[side][2]));
      s += '[';
      for (int k = 0; k < 3; ++k) num(s, at[k], 4), s += ',';
      for (int k = 0; k < 3; ++k) {
        num(s, f[k], 1);
        if (k < 2) s += ',';
      }
      s += ']';
    }
    s += "],\"sliding\":";
    num(s, sliding_col >= 0 ? t.at(row, sliding_col) : std::numeric_limits<double>::quiet_NaN(), 0);
    s += '}';
  }
  s += "]}";
  return s;
}

std::string writeViewer(const Motion& m, const TrajectoryPoses& poses, const std::vector<size_t>& rows,
                        const std::string& path) {
  std::string page = render::kViewerHtml;
  const std::string data_mark = "/*SIMPLAN_DATA*/", title_mark = "SIMPLAN_TITLE";
  const size_t d = page.find(data_mark);
  if (d == std::string::npos) throw std::logic_error("viewer template lacks its data mark");
  page.replace(d, data_mark.size(), viewerData(m, poses, rows));
  for (size_t at; (at = page.find(title_mark)) != std::string::npos;)
    page.replace(at, title_mark.size(), htmlEscape(m.model.name + " - " + fs::path(m.problem_path).stem().string()));
  writeFileAtomically(path, page);
  return path;
}

}  // namespace

RenderResult renderRun(const std::string& run_dir, const std::string& out_dir, const RenderOptions& o) {
  if (!fs::is_directory(run_dir)) throw Error(run_dir, 0, "", "no such run folder");
  if (o.snapshots < 1 && o.times.empty()) throw Error("", 0, "--snapshots", "must be at least 1");
  if (o.panel_width < 64 || o.panel_height < 64) throw Error("", 0, "--size", "panels must be at least 64 x 64 pixels");
  if (!(o.viewer_fps > 0)) throw Error("", 0, "--fps", "must be positive");
  const Motion m(run_dir, o.problem);
  const TrajectoryPoses poses(m.model, m.table);
  const int time_col = m.table.column("time");
  const double t0 = poses.time(0), t1 = poses.time(m.table.rows() - 1);
  fs::create_directories(out_dir);
  RenderResult r;

  if (o.strip) {
    std::vector<size_t> rows;
    if (!o.times.empty()) {
      for (double t : o.times) {
        if (t < t0 - 1e-9 || t > t1 + 1e-9) {
          char buf[128];
          std::snprintf(buf, sizeof buf, "%g s is outside the motion's %g .. %g s", t, t0, t1);
          throw Error(m.table.path, 0, "--times", buf);
        }
        rows.push_back(rowAt(m.table, time_col, t));
      }
    } else {
      for (int k = 0; k < o.snapshots; ++k)
        rows.push_back(rowAt(m.table, time_col, o.snapshots == 1 ? t1 : t0 + (t1 - t0) * k / (o.snapshots - 1)));
    }
    for (size_t row : rows) r.snapshot_times.push_back(poses.time(row));
    r.strip_path = writeStrip(m, poses, rows, o, (fs::path(out_dir) / "snapshots.png").string());
  }
  if (o.viewer) {
    std::vector<size_t> rows;
    const int n = std::max(1, static_cast<int>(std::floor((t1 - t0) * o.viewer_fps)) + 1);
    for (int k = 0; k < n; ++k) {
      const size_t row = rowAt(m.table, time_col, t0 + k / o.viewer_fps);
      if (rows.empty() || row != rows.back()) rows.push_back(row);
    }
    if (rows.back() != m.table.rows() - 1) rows.push_back(m.table.rows() - 1);
    r.viewer_frames = static_cast<int>(rows.size());
    r.viewer_path = writeViewer(m, poses, rows, (fs::path(out_dir) / "viewer.html").string());
  }
  return r;
}

}  // namespace simplan
