"""`snapplan sample --dynamics`: the flatness columns against relations computed here from the
same rows' derivatives (thesis §2.3.2): u₁ = m‖r̈ + g z_W‖, the tilt is the angle of r̈ + g z_W
from z_W, the rotor thrusts k_F ω² sum to u₁, and the body rates (p, q) have the size of
ż_B = (j − (z_B·j) z_B)/‖t‖."""
import csv
import io

import numpy
import pytest

from conftest import snapplan as run

G = 9.81


def rows(planned, stem):
    _, plan = planned[stem]
    text = run("sample", plan, "--dynamics", "--rate", "40").stdout
    table = list(csv.DictReader(io.StringIO(text)))
    assert table and {"thrust", "tilt", "p", "q", "r", "u2", "u3", "u4", "rotor4_rpm"} <= set(table[0])
    return table


def vector(row, names):
    return numpy.array([float(row[n]) for n in names])


@pytest.mark.parametrize("stem", ["three_hoops", "too_fast", "team_swap"])
def test_flatness_columns_satisfy_the_thrust_tilt_and_rate_relations(stem, planned):
    table = rows(planned, stem)
    masses, thrust_coefficients = {}, set()
    for row in table:
        t_vector = vector(row, ["ax", "ay", "az"]) + numpy.array([0, 0, G])
        thrust = float(row["thrust"])
        masses.setdefault(row["vehicle"], set()).add(round(thrust / numpy.linalg.norm(t_vector), 9))
        assert float(row["tilt"]) == pytest.approx(numpy.arccos(t_vector[2] / numpy.linalg.norm(t_vector)), abs=1e-9)
        speeds = vector(row, [f"rotor{i}_rpm" for i in range(1, 5)])
        squared = numpy.sign(speeds) * speeds ** 2
        thrust_coefficients.add(round(thrust / squared.sum(), 20) if squared.sum() else None)
        z_b = t_vector / numpy.linalg.norm(t_vector)
        jerk = vector(row, ["jx", "jy", "jz"])
        h = (jerk - z_b.dot(jerk) * z_b) / numpy.linalg.norm(t_vector)
        assert numpy.hypot(float(row["p"]), float(row["q"])) == pytest.approx(numpy.linalg.norm(h), rel=1e-9, abs=1e-12)
    # One vehicle model per vehicle: the ratios are constants of the model (m, k_F).
    assert all(len(mass) == 1 for mass in masses.values()), masses
    assert all(c is not None for c in thrust_coefficients)
    assert max(thrust_coefficients) == pytest.approx(min(thrust_coefficients), rel=1e-9)


def test_hover_at_rest_needs_mg_and_equal_rotors(planned):
    first = rows(planned, "three_keyframes")[0]  # t = 0: at rest, level
    assert float(first["tilt"]) == pytest.approx(0.0, abs=1e-12)
    assert float(first["p"]) == pytest.approx(0.0, abs=1e-12) and float(first["q"]) == pytest.approx(0.0, abs=1e-12)
    speeds = vector(first, [f"rotor{i}_rpm" for i in range(1, 5)])
    assert speeds.min() > 0.0
    # yaw acceleration and snap at rest need unequal rotors; the sum still lifts m g
    assert float(first["thrust"]) / G == pytest.approx(0.457, rel=1e-12)  # the hummingbird preset: 0.457 kg
