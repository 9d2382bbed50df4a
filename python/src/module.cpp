// The compiled part of the Python module `snapplan` (python/snapplan/__init__.py wraps it):
// reading problems and plans, planning, and evaluating plans into NumPy arrays. Problems are
// opaque here; their fields are the file format's (docs/file-formats.md), so Python builds
// them as dicts and passes JSON.
#include "snapplan/planner/io/plan_file.h"
#include "snapplan/planner/io/problem_file.h"
#include "snapplan/planner/keyframe_planner.h"

#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>

namespace py = pybind11;
namespace sp = snapplan::planner;

namespace {

using Errors = std::vector<std::pair<std::string, std::string>>;

Errors pairs(const std::vector<sp::ValidationError>& errors) {
  Errors out;
  for (const auto& error : errors) out.emplace_back(error.path, error.reason);
  return out;
}

// (problem or None, [(path, reason)]): __init__.py raises InvalidProblem on errors.
std::pair<std::optional<sp::Problem>, Errors> read_problem(const std::string& text) {
  sp::ProblemReadResult read = sp::read_problem_text(text);
  return {std::move(read.problem), pairs(read.errors)};
}

std::pair<std::optional<sp::Plan>, Errors> read_plan(const std::string& text) {
  sp::PlanReadResult read = sp::read_plan_text(text);
  return {std::move(read.plan), pairs(read.errors)};
}

sp::QpBackend backend(const std::string& solver) {
  if (solver == "auto") return sp::QpBackend::kAuto;
  if (solver == "active-set") return sp::QpBackend::kActiveSet;
  if (solver == "ipopt") return sp::QpBackend::kIpopt;
  throw py::value_error("solver: must be \"auto\", \"active-set\" or \"ipopt\", got \"" + solver + "\"");
}

// fit_margin: 0 no fitting, else PlanOptions::limit_margin in (0, 1].
sp::Plan plan(const sp::Problem& problem, const std::string& solver, double fit_margin, bool feasibility,
              bool require_feasible) {
  if (!(fit_margin == 0.0 || (fit_margin > 0.0 && fit_margin <= 1.0)))
    throw py::value_error("fit_limits: must be False, True or a margin in (0, 1]");
  const sp::PlanOptions options{.backend = backend(solver),
                                .feasibility = feasibility,
                                .fit_limits = fit_margin > 0.0,
                                .limit_margin = fit_margin > 0.0 ? fit_margin : 1.0,
                                .require_feasible = require_feasible};
  py::gil_scoped_release release;  // planning touches no Python object
  return sp::plan_keyframes(problem, options);
}

sp::Axis axis_named(const std::string& name) {
  if (name == "x") return sp::Axis::kX;
  if (name == "y") return sp::Axis::kY;
  if (name == "z") return sp::Axis::kZ;
  if (name == "yaw") return sp::Axis::kYaw;
  throw py::value_error("axis: must be \"x\", \"y\", \"z\" or \"yaw\", got \"" + name + "\"");
}

// One row per segment: the axis's Legendre coefficients (B), or its power-basis ones in local time.
Eigen::MatrixXd coefficients(const sp::VehiclePlan& vehicle, const std::string& name, bool monomial) {
  const sp::PiecewisePolynomial& axis = vehicle.axis(axis_named(name));
  Eigen::MatrixXd rows(axis.segment_count(), axis.basis().coefficients());
  for (int w = 0; w < axis.segment_count(); ++w)
    rows.row(w) = (monomial ? axis.monomial_coefficients(w) : axis.coefficients(w)).transpose();
  return rows;
}

// Sampling arguments from Python: times inside the plan's span, a derivative order >= 0.
void check_sample(const sp::VehiclePlan& vehicle, const Eigen::VectorXd& times, int order) {
  for (double t : times)
    if (!(t >= vehicle.start_time() && t <= vehicle.end_time()))
      throw py::value_error("times: " + std::to_string(t) + " is outside the plan's span [" +
                            std::to_string(vehicle.start_time()) + ", " + std::to_string(vehicle.end_time()) +
                            "]");
  if (order < 0) throw py::value_error("order: must be a derivative order >= 0");
}

void define_plans(py::module_& m) {
  py::class_<sp::VehiclePlan>(m, "VehiclePlan")
      .def_readonly("id", &sp::VehiclePlan::id)
      .def_readonly("model", &sp::VehiclePlan::model)
      .def_readonly("cost", &sp::VehiclePlan::cost)
      .def_readonly("yaw_cost", &sp::VehiclePlan::yaw_cost)
      .def_property_readonly("start_time", &sp::VehiclePlan::start_time)
      .def_property_readonly("end_time", &sp::VehiclePlan::end_time)
      .def_property_readonly("knots", [](const sp::VehiclePlan& v) { return v.axis(sp::Axis::kX).knots(); })
      .def("coefficients", &coefficients, py::arg("axis"), py::arg("monomial") = false)
      .def(
          "sample",
          [](const sp::VehiclePlan& v, const Eigen::VectorXd& times, int order) {
            check_sample(v, times, order);
            return Eigen::MatrixXd(v.sample(times, order));
          },
          py::arg("times"), py::arg("order") = 0)
      .def(
          "sample_yaw",
          [](const sp::VehiclePlan& v, const Eigen::VectorXd& times, int order) {
            check_sample(v, times, order);
            return v.sample_yaw(times, order);
          },
          py::arg("times"), py::arg("order") = 0);

  py::class_<sp::Plan>(m, "Plan")
      .def_property_readonly("status", [](const sp::Plan& p) { return std::string(to_string(p.status)); })
      .def_readonly("message", &sp::Plan::message)
      .def_property_readonly("ok", &sp::Plan::ok)
      .def_readonly("cost", &sp::Plan::cost)
      .def_readonly("yaw_cost", &sp::Plan::yaw_cost)
      .def_readonly("solve_time_s", &sp::Plan::solve_time_s)
      .def_readonly("vehicles", &sp::Plan::vehicles)
      .def_property_readonly("errors", [](const sp::Plan& p) { return pairs(p.errors); })
      .def("brief", &sp::Plan::brief)
      .def("report", &sp::Plan::report)
      .def(
          "to_json",
          [](const sp::Plan& p, bool monomial) { return sp::write_plan_text(p, {.monomial = monomial}); },
          py::arg("monomial") = false);
}

}  // namespace

PYBIND11_MODULE(_snapplan, m) {
  m.doc() = "snapplan's compiled core; use the package `snapplan`";
  py::class_<sp::Problem>(m, "Problem");
  define_plans(m);
  m.def("read_problem_text", &read_problem, py::arg("text"));
  m.def("read_plan_text", &read_plan, py::arg("text"));
  m.def("plan", &plan, py::arg("problem"), py::arg("solver") = "auto", py::arg("fit_margin") = 0.0,
        py::arg("feasibility") = true, py::arg("require_feasible") = false);
}
