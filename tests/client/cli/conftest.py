"""Shared by the command-line tests written in Python (test_export.py, test_plot.py,
test_sample_dynamics.py): every example planned once by `snapplan plan`. CTest sets SNAPPLAN_CLI,
SNAPPLAN_EXAMPLES and PYTHONPATH (the build's `snapplan` module: our own evaluation)."""
import json
import os
import pathlib
import subprocess

import pytest

CLI = os.environ["SNAPPLAN_CLI"]
EXAMPLES = pathlib.Path(os.environ["SNAPPLAN_EXAMPLES"])
EXAMPLE_PROBLEMS = sorted(EXAMPLES.glob("*.json"))


def snapplan(*arguments, check=True):
    return subprocess.run([CLI, *map(str, arguments)], check=check, capture_output=True, text=True)


@pytest.fixture(scope="session")
def planned(tmp_path_factory):
    """{example stem: (problem path, plan path)} for every example."""
    folder = tmp_path_factory.mktemp("plans")
    plans = {}
    for problem in EXAMPLE_PROBLEMS:
        plan = folder / f"{problem.stem}.plan.json"
        snapplan("plan", problem, "-o", plan, "-q")
        plans[problem.stem] = (problem, plan)
    return plans


@pytest.fixture(scope="session")
def planned_degree_7(tmp_path_factory):
    """The examples again with basis.coefficients 8 (degree 7, the Crazyflie's), where valid."""
    folder = tmp_path_factory.mktemp("plans8")
    plans = {}
    for problem in EXAMPLE_PROBLEMS:
        text = json.loads(problem.read_text())
        basis = text.setdefault("basis", {})
        if basis.get("minimize_derivative", 4) > 4:
            continue
        basis["coefficients"] = 8
        source = folder / problem.name
        source.write_text(json.dumps(text))
        plan = folder / f"{problem.stem}.plan.json"
        if snapplan("plan", source, "-o", plan, "-q", check=False).returncode == 0:
            plans[problem.stem] = plan
    return plans
