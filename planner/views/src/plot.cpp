#include "snapplan/planner/views/plot.h"

#include "snapplan/planner/views/dynamics.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <numbers>
#include <sstream>

namespace snapplan::planner {

namespace {

constexpr double kWidth = 1200.0;
constexpr double kViewHeight = 460.0;
constexpr double kProfileHeight = 150.0;
constexpr int kMaxDrawnFaces = 64;  // vertex enumeration below is O(F⁴)
const char* const kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b"};

const char* colour(size_t vehicle) { return kPalette[vehicle % std::size(kPalette)]; }

std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

// A rectangle of the picture showing [u0, u1] × [v0, v1] of the data (v up).
struct Frame {
  double x = 0, y = 0, width = 0, height = 0;
  double u0 = 0, u1 = 1, v0 = 0, v1 = 1;

  double px(double u) const { return x + (u - u0) / (u1 - u0) * width; }
  double py(double v) const { return y + height - (v - v0) / (v1 - v0) * height; }
};

// Data bounds grown by 5 % (and to a minimum size, for a straight or still path).
void pad(double& lo, double& hi) {
  const double span = std::max(hi - lo, 1e-3 * std::max(1.0, std::abs(hi)));
  const double mid = 0.5 * (lo + hi);
  lo = mid - 0.55 * span;
  hi = mid + 0.55 * span;
}

// Same scale on both axes: the data window grown to the frame's aspect ratio.
void equal_aspect(Frame& f) {
  pad(f.u0, f.u1);
  pad(f.v0, f.v1);
  const double scale = std::max((f.u1 - f.u0) / f.width, (f.v1 - f.v0) / f.height);
  const double cu = 0.5 * (f.u0 + f.u1), cv = 0.5 * (f.v0 + f.v1);
  f.u0 = cu - 0.5 * scale * f.width;
  f.u1 = cu + 0.5 * scale * f.width;
  f.v0 = cv - 0.5 * scale * f.height;
  f.v1 = cv + 0.5 * scale * f.height;
}

class Svg {
 public:
  Svg() { out_ << std::fixed << std::setprecision(1); }  // 0.1 px
  std::ostringstream& raw() { return out_; }

  void polyline(const std::vector<Eigen::Vector2d>& points, const std::string& cls,
                const std::string& style) {
    out_ << "<polyline class=\"" << cls << "\" fill=\"none\" " << style << " points=\"";
    for (const auto& p : points) out_ << p.x() << ',' << p.y() << ' ';
    out_ << "\"/>\n";
  }
  void polygon(const std::vector<Eigen::Vector2d>& points, const std::string& cls, const std::string& style) {
    out_ << "<polygon class=\"" << cls << "\" " << style << " points=\"";
    for (const auto& p : points) out_ << p.x() << ',' << p.y() << ' ';
    out_ << "\"/>\n";
  }
  void rect(double x, double y, double w, double h, const std::string& cls, const std::string& style) {
    out_ << "<rect class=\"" << cls << "\" x=\"" << x << "\" y=\"" << y << "\" width=\"" << w
         << "\" height=\"" << h << "\" " << style << "/>\n";
  }
  void line(double x1, double y1, double x2, double y2, const std::string& cls, const std::string& style) {
    out_ << "<line class=\"" << cls << "\" x1=\"" << x1 << "\" y1=\"" << y1 << "\" x2=\"" << x2 << "\" y2=\""
         << y2 << "\" " << style << "/>\n";
  }
  void circle(double x, double y, double r, const std::string& cls, const std::string& style) {
    out_ << "<circle class=\"" << cls << "\" cx=\"" << x << "\" cy=\"" << y << "\" r=\"" << r << "\" "
         << style << "/>\n";
  }
  void text(double x, double y, const std::string& text, const std::string& style = "") {
    out_ << "<text x=\"" << x << "\" y=\"" << y << "\" " << style << ">" << escaped(text) << "</text>\n";
  }

 private:
  std::ostringstream out_;
};

// Corners of {p : A p ≤ b}: every feasible intersection of three faces.
std::vector<Eigen::Vector3d> vertices(const geometry::ConvexPolytope& shape) {
  std::vector<Eigen::Vector3d> out;
  const int f = shape.faces();
  if (f > kMaxDrawnFaces) return out;
  const double scale = 1.0 + shape.offsets.cwiseAbs().maxCoeff();
  for (int i = 0; i < f; ++i)
    for (int j = i + 1; j < f; ++j)
      for (int k = j + 1; k < f; ++k) {
        Eigen::Matrix3d a;
        a << shape.normals.row(i), shape.normals.row(j), shape.normals.row(k);
        if (std::abs(a.determinant()) < 1e-9) continue;
        const Eigen::Vector3d p =
            a.partialPivLu().solve(Eigen::Vector3d(shape.offsets[i], shape.offsets[j], shape.offsets[k]));
        if (shape.contains(p, 1e-9 * scale)) out.push_back(p);
      }
  return out;
}

// The convex hull (Andrew's monotone chain), counter-clockwise.
std::vector<Eigen::Vector2d> hull(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (points.size() < 3) return points;
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> chain(2 * points.size());
  size_t k = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    while (k >= 2 && cross(chain[k - 2], chain[k - 1], points[i]) <= 0) --k;
    chain[k++] = points[i];
  }
  for (size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(chain[k - 2], chain[k - 1], points[i]) <= 0) --k;
    chain[k++] = points[i];
  }
  chain.resize(k - 1);
  return chain;
}

bool is_axis_aligned_box(const geometry::ConvexPolytope& shape) {
  if (shape.faces() != 6) return false;
  for (int i = 0; i < 6; ++i)
    if (std::abs(shape.normals.row(i).cwiseAbs().maxCoeff() - 1.0) > 1e-12) return false;
  return true;
}

// What the views draw, in world coordinates.
struct Scene {
  std::vector<std::vector<Eigen::Vector3d>> paths;      // per vehicle
  std::vector<std::vector<Eigen::Vector3d>> keyframes;  // per vehicle
  std::vector<std::vector<Eigen::Vector3d>> steps;      // per vehicle: collision-step positions
  struct Solid {
    std::vector<Eigen::Vector3d> corners;
    std::string cls;  // "obstacle", "obstacle moving", "polytope"
    bool box = false;
  };
  std::vector<Solid> solids;
  struct Tube {
    Eigen::Vector3d from, to;
    double half_width;
  };
  std::vector<Tube> corridors;
};

const Vehicle* problem_vehicle(const Problem* problem, const std::string& id) {
  if (!problem) return nullptr;
  for (const Vehicle& vehicle : problem->vehicles)
    if (vehicle.id == id) return &vehicle;
  return nullptr;
}

void add_vehicle_shapes(const VehiclePlan& plan, const Vehicle& vehicle, Scene& scene) {
  const auto& knots = plan.axis(Axis::kX).knots();
  for (const Corridor& corridor : vehicle.corridors)
    if (corridor.segment + 1 < static_cast<int>(knots.size()))
      scene.corridors.push_back({plan.position(knots[corridor.segment]),
                                 plan.position(knots[corridor.segment + 1]), corridor.half_width});
  for (const PolytopeCorridor& polytope : vehicle.polytopes) {
    Eigen::Matrix<double, Eigen::Dynamic, 3> a(polytope.normals.size(), 3);
    for (size_t r = 0; r < polytope.normals.size(); ++r)
      a.row(r) = Eigen::RowVector3d(polytope.normals[r].data());
    const Eigen::VectorXd b =
        Eigen::Map<const Eigen::VectorXd>(polytope.offsets.data(), polytope.offsets.size());
    scene.solids.push_back({vertices(geometry::ConvexPolytope::from_half_spaces(a, b)), "polytope", false});
  }
}

void add_obstacles(const Plan& plan, const Problem& problem, Scene& scene) {
  double start = 0.0, end = 0.0;
  if (!plan.vehicles.empty()) {
    start = plan.vehicles.front().start_time();
    end = plan.vehicles.front().end_time();
  }
  for (const Obstacle& obstacle : problem.obstacles) {
    const bool moving = !obstacle.path.empty() || obstacle.velocity != std::array<double, 3>{};
    const bool box = is_axis_aligned_box(obstacle.shape);
    const std::vector<double> times =
        moving ? std::vector<double>{start, 0.5 * (start + end), end} : std::vector{start};
    for (double t : times)
      scene.solids.push_back({vertices(obstacle.at(t)), moving ? "obstacle moving" : "obstacle", box});
  }
}

Scene scene_of(const Plan& plan, const Problem* problem, const PlotOptions& options) {
  Scene scene;
  for (const VehiclePlan& vehicle : plan.vehicles) {
    std::vector<Eigen::Vector3d> path, keyframes, steps;
    for (int i = 0; i <= options.path_samples; ++i)
      path.push_back(vehicle.position(vehicle.start_time() + (vehicle.end_time() - vehicle.start_time()) * i /
                                                                 options.path_samples));
    const auto& knots = vehicle.axis(Axis::kX).knots();
    for (double t : knots) keyframes.push_back(vehicle.position(t));
    if (problem && !problem->obstacles.empty()) {
      const int n = problem->collision.steps_per_segment;
      for (size_t w = 0; w + 1 < knots.size(); ++w)
        for (int k = 1; k <= n; ++k)
          steps.push_back(vehicle.position(knots[w] + (knots[w + 1] - knots[w]) * k / (n + 1)));
    }
    scene.paths.push_back(std::move(path));
    scene.keyframes.push_back(std::move(keyframes));
    scene.steps.push_back(std::move(steps));
    if (const Vehicle* spec = problem_vehicle(problem, vehicle.id)) add_vehicle_shapes(vehicle, *spec, scene);
  }
  if (problem) add_obstacles(plan, *problem, scene);
  return scene;
}

// The outline of a corridor's tube in one view: the band ±half_width around the line.
std::vector<Eigen::Vector2d> tube_outline(const Scene::Tube& tube, int u, int v) {
  const Eigen::Vector2d a(tube.from[u], tube.from[v]), b(tube.to[u], tube.to[v]);
  Eigen::Vector2d d = b - a;
  const Eigen::Vector2d n =
      d.norm() > 1e-12 ? Eigen::Vector2d(-d.y(), d.x()).normalized() : Eigen::Vector2d(0, 1);
  const double w = tube.half_width;
  return {a + w * n, b + w * n, b - w * n, a - w * n};
}

void draw_view(Svg& svg, const Scene& scene, Frame frame, int u, int v, const std::string& title) {
  auto grow = [&frame, first = true](double pu, double pv) mutable {
    if (first) frame.u0 = frame.u1 = pu, frame.v0 = frame.v1 = pv, first = false;
    frame.u0 = std::min(frame.u0, pu), frame.u1 = std::max(frame.u1, pu);
    frame.v0 = std::min(frame.v0, pv), frame.v1 = std::max(frame.v1, pv);
  };
  for (const auto& path : scene.paths)
    for (const auto& p : path) grow(p[u], p[v]);
  for (const auto& solid : scene.solids)
    for (const auto& p : solid.corners) grow(p[u], p[v]);
  equal_aspect(frame);
  auto px = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d(frame.px(p[u]), frame.py(p[v])); };
  svg.rect(frame.x, frame.y, frame.width, frame.height, "frame", "fill=\"#fafafa\" stroke=\"#888\"");
  const char* names = "xyz";
  svg.text(frame.x + 4, frame.y - 6, title + " (" + names[u] + " right, " + names[v] + " up; equal scales)",
           "font-size=\"13\"");
  for (const auto& solid : scene.solids) {
    std::vector<Eigen::Vector2d> flat;
    for (const auto& p : solid.corners) flat.push_back(px(p));
    if (flat.empty()) continue;
    const std::string style =
        solid.cls == "polytope" ? "fill=\"#2ca02c\" fill-opacity=\"0.12\" stroke=\"#2ca02c\""
        : solid.cls == "obstacle"
            ? "fill=\"#555\" fill-opacity=\"0.55\" stroke=\"#222\""
            : "fill=\"#555\" fill-opacity=\"0.2\" stroke=\"#222\" stroke-dasharray=\"4 3\"";
    if (solid.box) {
      const auto [lo, hi] =
          std::minmax_element(flat.begin(), flat.end(), [](auto& a, auto& b) { return a.x() < b.x(); });
      const auto [bottom, top] =
          std::minmax_element(flat.begin(), flat.end(), [](auto& a, auto& b) { return a.y() < b.y(); });
      svg.rect(lo->x(), bottom->y(), hi->x() - lo->x(), top->y() - bottom->y(), solid.cls, style);
    } else {
      svg.polygon(hull(flat), solid.cls, style);
    }
  }
  for (const auto& tube : scene.corridors) {
    std::vector<Eigen::Vector2d> outline;
    for (const auto& q : tube_outline(tube, u, v)) outline.push_back({frame.px(q.x()), frame.py(q.y())});
    svg.polygon(outline, "corridor", "fill=\"#ff7f0e\" fill-opacity=\"0.15\" stroke=\"#ff7f0e\"");
  }
  for (size_t i = 0; i < scene.paths.size(); ++i) {
    std::vector<Eigen::Vector2d> line;
    for (const auto& p : scene.paths[i]) line.push_back(px(p));
    svg.polyline(
        line, "path",
        "data-vehicle=\"" + std::to_string(i) + "\" stroke=\"" + colour(i) + "\" stroke-width=\"2\"");
    for (const auto& p : scene.steps[i])
      svg.circle(px(p).x(), px(p).y(), 1.6, "collision-step", "fill=\"#000\"");
    for (const auto& p : scene.keyframes[i])
      svg.circle(px(p).x(), px(p).y(), 4.5, "keyframe",
                 std::string("fill=\"white\" stroke=\"") + colour(i) + "\" stroke-width=\"2\"");
  }
}

// One time profile: every vehicle's curves, the limits, and where a limit is exceeded.
struct Curve {
  size_t vehicle = 0;
  std::vector<double> times, values;
};
struct Profile {
  std::string title, unit;
  std::vector<Curve> curves;
  std::vector<double> upper_limits, lower_limits;  // one per vehicle (NaN: none)
};

void draw_infeasible(Svg& svg, const Frame& f, const Curve& curve, double lower, double upper) {
  size_t i = 0;
  while (i < curve.values.size()) {
    auto bad = [&](size_t k) { return curve.values[k] > upper || curve.values[k] < lower; };
    if (!bad(i)) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j + 1 < curve.values.size() && bad(j + 1)) ++j;
    const double x0 = f.px(curve.times[i]), x1 = f.px(curve.times[j]);
    svg.rect(x0 - 1, f.y, std::max(2.0, x1 - x0 + 2), f.height, "infeasible",
             "fill=\"#d62728\" fill-opacity=\"0.18\"");
    i = j + 1;
  }
}

void draw_profile(Svg& svg, const Profile& profile, Frame f) {
  f.u0 = 1e300, f.u1 = -1e300, f.v0 = 1e300, f.v1 = -1e300;
  for (const Curve& c : profile.curves) {
    f.u0 = std::min(f.u0, c.times.front()), f.u1 = std::max(f.u1, c.times.back());
    for (double value : c.values) f.v0 = std::min(f.v0, value), f.v1 = std::max(f.v1, value);
  }
  for (const auto* limits : {&profile.upper_limits, &profile.lower_limits})
    for (double limit : *limits)
      if (std::isfinite(limit)) f.v0 = std::min(f.v0, limit), f.v1 = std::max(f.v1, limit);
  pad(f.v0, f.v1);
  if (!(f.u1 > f.u0)) f.u1 = f.u0 + 1.0;
  svg.rect(f.x, f.y, f.width, f.height, "frame", "fill=\"#fafafa\" stroke=\"#888\"");
  std::ostringstream range;
  range << std::setprecision(4) << profile.title << " (" << profile.unit << "), " << f.v0 << " to " << f.v1
        << "; t from " << f.u0 << " to " << f.u1 << " s";
  svg.text(f.x + 4, f.y - 5, range.str(), "font-size=\"12\"");
  for (const Curve& c : profile.curves) {
    const double upper = profile.upper_limits[c.vehicle], lower = profile.lower_limits[c.vehicle];
    draw_infeasible(svg, f, c, std::isfinite(lower) ? lower : -INFINITY,
                    std::isfinite(upper) ? upper : INFINITY);
    std::vector<Eigen::Vector2d> line;
    for (size_t k = 0; k < c.times.size(); ++k) line.push_back({f.px(c.times[k]), f.py(c.values[k])});
    svg.polyline(line, "profile", std::string("stroke=\"") + colour(c.vehicle) + "\" stroke-width=\"1.5\"");
  }
  for (const auto* limits : {&profile.upper_limits, &profile.lower_limits})
    for (size_t v = 0; v < limits->size(); ++v)
      if (std::isfinite((*limits)[v]))
        svg.line(f.x, f.py((*limits)[v]), f.x + f.width, f.py((*limits)[v]), "limit",
                 std::string("stroke=\"") + colour(v) + "\" stroke-dasharray=\"6 4\"");
}

std::vector<Profile> profiles_of(const Plan& plan, const std::vector<VehicleModel>& models, int samples) {
  const double none = NAN;
  std::vector<Profile> profiles = {{"speed", "m/s", {}, {}, {}},
                                   {"acceleration", "m/s^2", {}, {}, {}},
                                   {"thrust", "N", {}, {}, {}},
                                   {"tilt", "deg", {}, {}, {}},
                                   {"body rate |(p, q)|", "rad/s", {}, {}, {}},
                                   {"yaw rate |r|", "rad/s", {}, {}, {}},
                                   {"rotor speeds", "rpm", {}, {}, {}}};
  for (size_t v = 0; v < plan.vehicles.size(); ++v) {
    const VehiclePlan& vehicle = plan.vehicles[v];
    const VehicleModel& m = models[v];
    const double rad = 180.0 / std::numbers::pi;
    const std::array<std::pair<double, double>, 7> limits = {
        {{none, none},
         {none, none},
         {4 * m.min_rotor_thrust(), 4 * m.max_rotor_thrust()},
         {none, m.max_tilt * rad},
         {none, m.max_body_rate_xy},
         {none, m.max_yaw_rate},
         {m.min_rotor_speed, m.max_rotor_speed}}};
    for (size_t p = 0; p < profiles.size(); ++p) {
      profiles[p].lower_limits.push_back(limits[p].first > 0 ? limits[p].first : none);
      profiles[p].upper_limits.push_back(limits[p].second > 0 ? limits[p].second : none);
    }
    DynamicsSampler sampler(vehicle, m);
    std::vector<Curve> curves(6 + 4, Curve{v, {}, {}});
    for (int i = 0; i <= samples; ++i) {
      const double t = vehicle.start_time() + (vehicle.end_time() - vehicle.start_time()) * i / samples;
      const FlatState s = sampler.at(t);
      const double values[] = {vehicle.velocity(t).norm(),
                               vehicle.acceleration(t).norm(),
                               s.thrust,
                               s.tilt() * rad,
                               s.body_rate.head<2>().norm(),
                               std::abs(s.body_rate.z()),
                               s.signed_rotor_speed(0),
                               s.signed_rotor_speed(1),
                               s.signed_rotor_speed(2),
                               s.signed_rotor_speed(3)};
      for (size_t c = 0; c < curves.size(); ++c)
        curves[c].times.push_back(t), curves[c].values.push_back(values[c]);
    }
    for (size_t c = 0; c < curves.size(); ++c)
      profiles[std::min<size_t>(c, 6)].curves.push_back(std::move(curves[c]));
  }
  return profiles;
}

std::string default_title(const Plan& plan) {
  std::ostringstream title;
  title << std::setprecision(6) << "snapplan plan: " << to_string(plan.status) << ", cost " << plan.cost
        << ", " << plan.vehicles.size() << " vehicle(s)";
  return title.str();
}

std::string svg_of(const Plan& plan, const std::vector<VehicleModel>& models, const Problem* problem,
                   const PlotOptions& options) {
  const std::vector<Profile> profiles = profiles_of(plan, models, std::max(2, options.profile_samples));
  const double height = 60 + kViewHeight + 40 + profiles.size() * (kProfileHeight + 34) + 30;
  Svg svg;
  svg.raw() << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << height
            << "\" viewBox=\"0 0 " << kWidth << ' ' << height << "\" font-family=\"sans-serif\">\n";
  svg.rect(0, 0, kWidth, height, "background", "fill=\"white\"");
  svg.text(20, 26, options.title.empty() ? default_title(plan) : options.title, "font-size=\"17\"");
  for (size_t v = 0; v < plan.vehicles.size(); ++v)
    svg.text(20 + 150.0 * v, 46, plan.vehicles[v].id,
             std::string("fill=\"") + colour(v) + "\" font-size=\"13\"");
  const Scene scene = scene_of(plan, problem, options);
  draw_view(svg, scene, {20, 70, 570, kViewHeight}, 0, 1, "top view");
  draw_view(svg, scene, {610, 70, 570, kViewHeight}, 0, 2, "side view");
  double y = 70 + kViewHeight + 50;
  for (const Profile& profile : profiles) {
    draw_profile(svg, profile, {20, y, kWidth - 40, kProfileHeight});
    y += kProfileHeight + 34;
  }
  svg.raw() << "</svg>\n";
  return svg.raw().str();
}

}  // namespace

std::string plot_plan(const Plan& plan, const std::vector<VehicleModel>& models, const Problem* problem,
                      PlotFormat format, const PlotOptions& options) {
  if (models.size() != plan.vehicles.size()) throw std::invalid_argument("plot_plan: one model per vehicle");
  const std::string svg = svg_of(plan, models, problem, options);
  if (format == PlotFormat::kSvg) return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + svg;
  const std::string title = escaped(options.title.empty() ? default_title(plan) : options.title);
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + title +
         "</title>\n<style>body{margin:0;background:#fff}</style></head>\n<body>\n" + svg +
         "</body></html>\n";
}

}  // namespace snapplan::planner
