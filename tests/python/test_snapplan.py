"""The Python module `snapplan` (python/), run by CTest as python.module with PYTHONPATH at the
build's python folder; SNAPPLAN_CLI is the `snapplan` program, SNAPPLAN_EXAMPLES the examples."""
import json
import os
import pathlib
import subprocess

import numpy
import pytest

import snapplan

EXAMPLES = pathlib.Path(os.environ["SNAPPLAN_EXAMPLES"])
CLI = os.environ["SNAPPLAN_CLI"]


def cli_plan(problem, tmp_path):
    out = tmp_path / "plan.json"
    subprocess.run([CLI, "plan", str(problem), "-o", str(out), "-q"], check=True)
    return json.loads(out.read_text())


def test_same_coefficients_as_the_command_line_bit_for_bit(tmp_path):
    problem = EXAMPLES / "three_keyframes.json"
    reference = cli_plan(problem, tmp_path)
    plan = snapplan.plan(problem)
    assert plan.status == reference["status"] == "optimal"
    assert plan.cost == reference["cost"]
    quad = plan.vehicles[0]
    for axis in ("x", "y", "z", "yaw"):
        expected = numpy.array([segment[axis] for segment in reference["vehicles"][0]["segments"]])
        assert numpy.array_equal(quad.coefficients(axis), expected), axis  # exact, not close
    assert quad.knots == [reference["vehicles"][0]["segments"][0]["t0"]] + [
        segment["t1"] for segment in reference["vehicles"][0]["segments"]]


def test_a_dict_is_the_file():
    from_file = snapplan.plan(EXAMPLES / "three_keyframes.json")
    text = json.loads((EXAMPLES / "three_keyframes.json").read_text())
    del text["format"]
    from_dict = snapplan.plan(text)
    assert numpy.array_equal(from_dict.vehicles[0].coefficients("x"), from_file.vehicles[0].coefficients("x"))


def test_sampling_agrees_with_an_independent_power_basis_evaluation():
    quad = snapplan.plan(EXAMPLES / "three_keyframes.json").vehicles[0]
    times = numpy.linspace(quad.start_time, quad.end_time, 301)
    for order in range(4):
        values = quad.sample(times, order)
        assert values.shape == (301, 3)
        for column, axis in enumerate("xyz"):
            monomial = quad.coefficients(axis, monomial=True)
            knots = quad.knots
            expected = []
            for t in times:
                w = min(numpy.searchsorted(knots, t, side="right") - 1, len(knots) - 2)
                derivative = numpy.polynomial.polynomial.polyder(monomial[w], order)
                expected.append(numpy.polynomial.polynomial.polyval(t - knots[w], derivative))
            # Legendre and power-basis evaluation differ by rounding: 1e-9 on values of order
            # 10 (snap of this plan reaches ~1e3, relative 1e-12).
            assert numpy.allclose(values[:, column], expected, rtol=1e-10, atol=1e-9), (axis, order)
    yaw = quad.sample_yaw(times)
    assert yaw[0] == pytest.approx(0.0, abs=1e-12) and yaw[-1] == pytest.approx(1.0, abs=1e-12)


def test_reports_are_python_objects():
    plan = snapplan.plan(EXAMPLES / "obstacles_wall_and_pillar.json")
    assert plan.ok
    vehicle_id = plan.vehicles[0].id
    report = plan.feasibility(vehicle_id)
    assert report.verdict in ("feasible", "infeasible", "undetermined")
    assert plan.peak(vehicle_id, "speed").value > 0.0
    assert plan.peak(vehicle_id, "thrust_max").limit > 0.0
    search = plan.obstacle_search(vehicle_id)
    assert search.nodes >= 1 and search.gap >= 0.0
    assert plan.clearance(vehicle_id) is not None
    with pytest.raises(KeyError):
        plan.feasibility("nobody")


def test_errors_carry_their_json_path():
    bad = {"vehicles": [{"id": "a", "model": "nonesuch",
                         "keyframes": [{"t": 0, "position": [0, 0, 0]}, {"t": -1, "position": [1, 0, 0]}]}]}
    with pytest.raises(snapplan.InvalidProblem) as raised:
        snapplan.Problem.from_dict(bad)
    paths = [path for path, _ in raised.value.errors]
    assert "vehicles[0].model" in paths and "vehicles[0].keyframes[1].t" in paths
    assert "vehicles[0].model" in str(raised.value)
    with pytest.raises(snapplan.InvalidPlan):
        snapplan.read_plan(EXAMPLES / "three_keyframes.json")  # a problem, not a plan
    with pytest.raises(ValueError, match="solver"):
        snapplan.plan(EXAMPLES / "three_keyframes.json", solver="cplex")
    quad = snapplan.plan(EXAMPLES / "three_keyframes.json").vehicles[0]
    with pytest.raises(ValueError, match="outside"):
        quad.sample(numpy.array([quad.end_time + 1.0]))


def test_a_failed_plan_raises_when_asked():
    problem = json.loads((EXAMPLES / "three_keyframes.json").read_text())
    # 2 m in 1.5 s cannot stay under 0.1 m/s: infeasible, not an exception.
    problem["vehicles"][0]["bounds"] = [{"derivative": "velocity", "min": [-0.1, -0.1, -0.1], "max": [0.1, 0.1, 0.1]}]
    result = snapplan.plan(problem)
    assert not result.ok and result.status == "infeasible"
    with pytest.raises(snapplan.PlanFailed) as raised:
        snapplan.plan(problem, check=True)
    assert raised.value.plan.status == "infeasible"


def test_flyability_options():
    too_fast = EXAMPLES / "too_fast.json"
    assert snapplan.plan(too_fast).status == "optimal"  # its constraints hold; the vehicle cannot fly it
    required = snapplan.plan(too_fast, require_feasible=True)
    assert required.status == "unflyable" and not required.ok
    assert "cannot be shown to fly" in required.message
    fitted = snapplan.plan(too_fast, fit_limits=0.9, require_feasible=True)  # 10 % of each limit in hand
    assert fitted.status == "optimal" and fitted.feasibility("quad").verdict == "feasible"
    assert fitted.vehicles[0].end_time > snapplan.plan(too_fast, fit_limits=True).vehicles[0].end_time
    with pytest.raises(ValueError, match="fit_limits"):
        snapplan.plan(too_fast, fit_limits=1.5)


def test_plan_files_round_trip(tmp_path):
    plan = snapplan.plan(EXAMPLES / "three_keyframes.json")
    path = tmp_path / "plan.json"
    path.write_text(plan.to_json())
    again = snapplan.read_plan(path)
    assert numpy.array_equal(again.vehicles[0].coefficients("z"), plan.vehicles[0].coefficients("z"))
    assert again.as_record().format == "snapplan.plan/1"


def test_the_example_script_runs():
    script = EXAMPLES / "plan_in_python.py"
    result = subprocess.run(["/usr/bin/python3", str(script)], check=True, capture_output=True, text=True)
    assert "peak speed" in result.stdout
