"""snapplan: minimum-snap trajectory planning for quadrotors, from Python.

    import snapplan
    problem = snapplan.read_problem("examples/three_keyframes.json")   # or Problem.from_dict({...})
    plan = snapplan.plan(problem)
    quad = plan.vehicles[0]
    times = numpy.linspace(quad.start_time, quad.end_time, 100)
    positions = quad.sample(times)            # 100 x 3; quad.sample(times, 1) for velocities
    plan.feasibility("quad").verdict          # the feasibility report, as attributes
    plan.peak("quad", "thrust_max").value     # one of its peaks

Problems are written as the problem file is (docs/file-formats.md): a dict with the same
fields. Bad input raises InvalidProblem, whose `errors` lists (JSON path, reason) pairs.
"""
import json as _json
import os as _os

from . import _snapplan
from ._snapplan import VehiclePlan  # noqa: F401  (documented: the elements of Plan.vehicles)

__all__ = ["InvalidProblem", "InvalidPlan", "PlanFailed", "Problem", "Plan", "VehiclePlan", "Record",
           "read_problem", "read_plan", "plan"]


class InvalidProblem(ValueError):
    """A problem that fails the file reader's checks; `errors`: [(json_path, reason), ...]."""

    def __init__(self, errors, source="problem"):
        self.errors = [tuple(error) for error in errors]
        lines = [f"{path or '(file)'}: {reason}" for path, reason in self.errors]
        super().__init__(f"{source}: {len(lines)} error(s)\n  " + "\n  ".join(lines))


class InvalidPlan(InvalidProblem):
    """A plan file that cannot be read; `errors` as for InvalidProblem."""


class PlanFailed(RuntimeError):
    """plan(..., check=True) found no plan; `plan` holds what the planner returned."""

    def __init__(self, plan):
        self.plan = plan
        super().__init__(plan.brief())


class Record(dict):
    """A JSON object of a plan file whose fields read as attributes too (report.verdict)."""

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def _records(value):
    if isinstance(value, dict):
        return Record((key, _records(item)) for key, item in value.items())
    if isinstance(value, list):
        return [_records(item) for item in value]
    return value


class Problem:
    """A validated problem, ready to plan."""

    def __init__(self, native, source):
        self._native = native
        self.source = source

    @classmethod
    def from_json(cls, text, source="problem"):
        native, errors = _snapplan.read_problem_text(text)
        if errors:
            raise InvalidProblem(errors, source)
        return cls(native, source)

    @classmethod
    def from_dict(cls, problem):
        """From a dict with the problem file's fields; "format" may be left out."""
        problem = dict(problem)
        problem.setdefault("format", "snapplan.problem/1")
        return cls.from_json(_json.dumps(problem, allow_nan=False), "problem")


def read_problem(path):
    """A problem file (snapplan.problem/1); raises InvalidProblem with every error."""
    with open(_os.fspath(path), "r", encoding="utf-8") as file:
        return Problem.from_json(file.read(), _os.fspath(path))


class Plan:
    """A plan: status, cost, the vehicles' trajectories (VehiclePlan: evaluate and sample them
    into NumPy arrays) and the reports of the plan file as Records."""

    def __init__(self, native):
        self._native = native
        self._file = None

    def __getattr__(self, name):  # status, message, ok, cost, yaw_cost, solve_time_s, vehicles, ...
        return getattr(self._native, name)

    def to_json(self, monomial=False):
        """The plan file `snapplan plan` writes (snapplan.plan/1)."""
        return self._native.to_json(monomial)

    def as_record(self):
        """The whole plan file as nested Records."""
        if self._file is None:
            self._file = _records(_json.loads(self._native.to_json(False)))
        return self._file

    def vehicle(self, vehicle_id):
        for vehicle in self._native.vehicles:
            if vehicle.id == vehicle_id:
                return vehicle
        raise KeyError(f"no vehicle {vehicle_id!r} in this plan")

    def _report(self, vehicle_id, field):
        for vehicle in self.as_record().get("vehicles", []):
            if vehicle["id"] == vehicle_id:
                return vehicle.get(field)
        raise KeyError(f"no vehicle {vehicle_id!r} in this plan")

    def feasibility(self, vehicle_id):
        """The feasibility report (peaks against the vehicle's limits), or None."""
        return self._report(vehicle_id, "feasibility")

    def peak(self, vehicle_id, quantity):
        """One peak of the feasibility report ("speed", "thrust_max", "tilt", "rotor_speed_max", ...):
        value, t, segment, bound, limit and verdict."""
        report = self.feasibility(vehicle_id)
        for peak in (report or {}).get("peaks", []):
            if peak.quantity == quantity:
                return peak
        raise KeyError(f"no peak {quantity!r} in the feasibility report of {vehicle_id!r}")

    def obstacle_search(self, vehicle_id):
        """The branch and bound's statistics (nodes, bound, gap, ...), or None without obstacles."""
        return self._report(vehicle_id, "obstacle_search")

    def clearance(self, vehicle_id):
        """FCL's clearance check of the vehicle's shape, or None without obstacles."""
        return self._report(vehicle_id, "clearance")

    def __repr__(self):
        return f"<snapplan.Plan {self._native.brief()}>"


def read_plan(path):
    """A plan file (snapplan.plan/1); raises InvalidPlan with every error."""
    with open(_os.fspath(path), "r", encoding="utf-8") as file:
        native, errors = _snapplan.read_plan_text(file.read())
    if errors:
        raise InvalidPlan(errors, _os.fspath(path))
    return Plan(native)


def plan(problem, solver="auto", fit_limits=False, feasibility=True, require_feasible=False, check=False):
    """Plans a Problem (or a dict, or a path to a problem file). fit_limits: True slows each
    plan to its vehicle's limits, a number in (0, 1] to that fraction of them; require_feasible:
    a plan the vehicle cannot be shown to fly is status "unflyable". With check=True, a result
    without a trajectory raises PlanFailed; otherwise look at plan.status / plan.ok."""
    if isinstance(problem, dict):
        problem = Problem.from_dict(problem)
    elif isinstance(problem, (str, _os.PathLike)):
        problem = read_problem(problem)
    margin = 1.0 if fit_limits is True else float(fit_limits or 0.0)
    result = Plan(_snapplan.plan(problem._native, solver, margin, feasibility, require_feasible))
    if check and not result.ok:
        raise PlanFailed(result)
    return result
