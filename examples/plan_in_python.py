#!/usr/bin/env python3
"""Planning from Python: a problem as a dict (the problem file's fields), a plan, its
trajectory sampled into NumPy arrays, and its feasibility report. Run by the tests
(tests/python); with an installed snapplan, `python3 examples/plan_in_python.py`."""
import numpy

import snapplan

problem = {
    "basis": {"coefficients": 10, "minimize_derivative": 4},
    "vehicles": [{
        "id": "quad", "model": "hummingbird",
        "keyframes": [
            {"t": 0.0, "position": [0, 0, 1]},                                  # at rest, yaw 0
            {"t": 1.5, "position": [1, 2, 1], "velocity": [None, 0.0, None]},   # None: free
            {"t": 3.0, "position": [2, 0, 1], "yaw": 1.0},
        ],
    }],
}
plan = snapplan.plan(problem, check=True)  # raises snapplan.InvalidProblem / PlanFailed
quad = plan.vehicles[0]
times = numpy.linspace(quad.start_time, quad.end_time, 301)
positions = quad.sample(times)        # 301 x 3
velocities = quad.sample(times, 1)
print(f"{plan.status}: cost {plan.cost:.2f}, {len(quad.knots) - 1} segments")
print(f"z at t = 1.5 s: {quad.sample(numpy.array([1.5]))[0, 2]:.6f} m")
print(f"peak speed {numpy.linalg.norm(velocities, axis=1).max():.3f} m/s on a 10 ms grid")
thrust = plan.peak("quad", "thrust_max")
print(f"feasibility: {plan.feasibility('quad').verdict}; peak thrust {thrust.value:.3f} N at t = {thrust.t:.3f} s "
      f"(limit {thrust.limit:.3f} N)")
