"""`snapplan export`: each format read back by a small reader of its own (here, from the file
alone) and evaluated with NumPy, against our evaluation of the plan (the `snapplan` module)."""
import csv
import io
import json
import re

import numpy
import pytest

import snapplan
from conftest import EXAMPLE_PROBLEMS, snapplan as run

AXES = ("x", "y", "z", "yaw")
# Our Legendre evaluation and a power-basis one differ by rounding: positions are O(10 m) and
# coefficients carry 17 digits, so 1e-9 leaves three orders of magnitude.
TOLERANCE = 1e-9


def polyval(coefficients, s):
    return numpy.polynomial.polynomial.polyval(s, numpy.asarray(coefficients, dtype=float))


def expect_pieces_match(vehicle, pieces, tolerance=TOLERANCE):
    """pieces: [(t0, duration, {axis: ascending coefficients})]; checks they tile the flight
    and agree with our evaluation at 50 local times per piece."""
    assert pieces[0][0] == pytest.approx(vehicle.start_time, abs=1e-9)
    end = pieces[-1][0] + pieces[-1][1]
    assert end == pytest.approx(vehicle.end_time, abs=1e-9 * max(1.0, vehicle.end_time))
    worst = 0.0
    for t0, duration, axes in pieces:
        local = numpy.linspace(0.0, duration, 50)
        times = numpy.clip(t0 + local, vehicle.start_time, vehicle.end_time)
        ours = numpy.column_stack([vehicle.sample(times), vehicle.sample_yaw(times)])
        theirs = numpy.column_stack([polyval(axes[a], local) for a in AXES])
        worst = max(worst, numpy.abs(ours - theirs).max())
    assert worst <= tolerance
    return worst


def read_crazyflie(text):
    rows = list(csv.reader(io.StringIO(text)))
    header = rows[0]
    assert header == ["Duration"] + [f"{a}^{j}" for a in AXES for j in range(8)]
    pieces, t0 = [], 0.0
    for row in rows[1:]:
        values = [float(v) for v in row]
        pieces.append((t0, values[0], {a: values[1 + 8 * i: 9 + 8 * i] for i, a in enumerate(AXES)}))
        t0 += values[0]
    return pieces


def read_eth_yaml(text):
    """The layout of mav_trajectory_generation's segments, read line by line (no YAML library)."""
    pieces, t0, current = [], 0.0, None
    for line in text.splitlines():
        if line == "segments:":
            continue
        if m := re.fullmatch(r"  - N: (\d+)", line):
            current = {"N": int(m.group(1)), "coefficients": []}
            pieces.append(current)
        elif m := re.fullmatch(r"    D: (\d+)", line):
            current["D"] = int(m.group(1))
        elif m := re.fullmatch(r"    time: (\d+)", line):
            current["time"] = int(m.group(1))
        elif line == "    coefficients:":
            pass
        elif m := re.fullmatch(r"      - \[(.*)\]", line):
            current["coefficients"].append([float(v) for v in m.group(1).split(",")])
        else:
            raise AssertionError(f"unexpected line {line!r}")
    out = []
    for piece in pieces:
        assert piece["D"] == 4 and len(piece["coefficients"]) == 4
        assert all(len(c) == piece["N"] for c in piece["coefficients"])
        duration = piece["time"] * 1e-9
        out.append((t0, duration, dict(zip(AXES, piece["coefficients"]))))
        t0 += duration
    return out


def vehicle_files(output, plan):
    if len(plan.vehicles) == 1:
        return {plan.vehicles[0].id: output}
    return {v.id: output.with_name(f"{output.stem}.{v.id}{output.suffix}") for v in plan.vehicles}


@pytest.mark.parametrize("stem", [p.stem for p in EXAMPLE_PROBLEMS])
def test_exact_formats_read_back_equal(stem, planned, tmp_path):
    _, plan_path = planned[stem]
    plan = snapplan.read_plan(plan_path)
    # monomial-json and csv: every vehicle in one file, knots as written.
    run("export", plan_path, "-f", "monomial-json", "-o", tmp_path / "m.json")
    data = json.loads((tmp_path / "m.json").read_text())
    assert data["format"] == "snapplan.monomial/1"
    for vehicle, written in zip(plan.vehicles, data["vehicles"]):
        assert written["id"] == vehicle.id
        expect_pieces_match(vehicle, [(s["t0"], s["t1"] - s["t0"], s) for s in written["segments"]])
    run("export", plan_path, "-f", "csv", "-o", tmp_path / "m.csv")
    rows = list(csv.DictReader(io.StringIO((tmp_path / "m.csv").read_text())))
    n = plan.as_record().basis.coefficients
    for vehicle in plan.vehicles:
        mine = [r for r in rows if r["vehicle"] == vehicle.id]
        expect_pieces_match(vehicle, [(float(r["t0"]), float(r["duration"]),
                                       {a: [float(r[f"{a}^{j}"]) for j in range(n)] for a in AXES}) for r in mine])
    # eth-yaml: one file per vehicle; durations in integer nanoseconds, so the knots are
    # taken from the durations within 1 ns each and compared at local times.
    run("export", plan_path, "-f", "eth-yaml", "-o", tmp_path / "eth.yaml")
    for vehicle in plan.vehicles:
        pieces = read_eth_yaml(vehicle_files(tmp_path / "eth.yaml", plan)[vehicle.id].read_text())
        knots = vehicle.knots
        assert len(pieces) == len(knots) - 1
        for (t0, duration, _), a, b in zip(pieces, knots, knots[1:]):
            assert abs(duration - (b - a)) <= 0.5e-9 + 1e-15 * b
        expect_pieces_match(vehicle, [(a, duration, axes) for (_, duration, axes), a in zip(pieces, knots)],
                            tolerance=TOLERANCE + 1e-9 * 10)  # a ns of clipping at the end, 10 m/s at most


def test_crazyflie_is_exact_at_degree_7(planned_degree_7, tmp_path):
    # with 8 coefficients the obstacle and team examples have no way round (infeasible): the
    # other nine remain
    assert len(planned_degree_7) >= 9
    for stem, plan_path in planned_degree_7.items():
        plan = snapplan.read_plan(plan_path)
        output = tmp_path / f"{stem}.csv"
        result = run("export", plan_path, "-f", "crazyflie", "-o", output)
        assert "refitted" not in result.stdout, stem
        for vehicle in plan.vehicles:
            expect_pieces_match(vehicle, read_crazyflie(vehicle_files(output, plan)[vehicle.id].read_text()))


@pytest.mark.parametrize("stem", [p.stem for p in EXAMPLE_PROBLEMS])
def test_crazyflie_refit_reports_the_deviation_a_dense_check_finds(stem, planned, tmp_path):
    _, plan_path = planned[stem]
    plan = snapplan.read_plan(plan_path)
    output = tmp_path / "cf.csv"
    result = run("export", plan_path, "-f", "crazyflie", "-o", output, "--max-deviation", "0.01", check=False)
    if result.returncode != 0:  # refused: it must say by how much
        assert "above --max-deviation" in result.stderr
        return
    reported = re.search(r"deviation ([0-9.e+-]+) m, ([0-9.e+-]+) rad", result.stdout)
    assert reported, result.stdout
    position, yaw = float(reported.group(1)), float(reported.group(2))
    dense_position = dense_yaw = 0.0
    for vehicle in plan.vehicles:
        pieces = read_crazyflie(vehicle_files(output, plan)[vehicle.id].read_text())
        for t0, duration, axes in pieces:
            local = numpy.linspace(0.0, duration, 3001)  # not the export's 1001 points
            times = numpy.clip(t0 + local, vehicle.start_time, vehicle.end_time)
            ours = vehicle.sample(times)
            theirs = numpy.column_stack([polyval(axes[a], local) for a in AXES[:3]])
            dense_position = max(dense_position, numpy.linalg.norm(ours - theirs, axis=1).max())
            dense_yaw = max(dense_yaw, numpy.abs(vehicle.sample_yaw(times) - polyval(axes["yaw"], local)).max())
        # the refit keeps position, velocity and acceleration continuous at every piece's start
        for (t0, d, a), (t1, _, b) in zip(pieces, pieces[1:]):
            for axis in AXES[:3]:
                for order in range(3):
                    left = polyval(numpy.polynomial.polynomial.polyder(a[axis], order), d)
                    right = polyval(numpy.polynomial.polynomial.polyder(b[axis], order), 0.0)
                    assert left == pytest.approx(right, rel=1e-6, abs=1e-6)
    assert position <= 0.01 and yaw <= 0.01
    # Time rounding of the file's durations (17 digits) is far below; the sampled maxima of a
    # smooth error curve at 1001 and 3001 points agree to about (1/1000)² relative.
    assert dense_position == pytest.approx(position, rel=1e-3, abs=1e-12)
    assert dense_yaw == pytest.approx(yaw, rel=1e-3, abs=1e-12)


def test_crazyflie_refuses_a_refit_beyond_the_tolerance(planned):
    _, plan_path = planned["obstacles_wall_and_pillar"]
    result = run("export", plan_path, "-f", "crazyflie", "--max-deviation", "1e-12", check=False)
    assert result.returncode == 3
    assert "above --max-deviation 1e-12" in result.stderr


def test_long_segments_are_split_exactly(planned_degree_7, tmp_path):
    slow = tmp_path / "slow.plan.json"
    run("scale", planned_degree_7["three_keyframes"], "--time", "40", "-o", slow)  # 60 s segments
    plan = snapplan.read_plan(slow)
    result = run("export", slow, "-f", "crazyflie", "--max-piece-duration", "7", "-o", tmp_path / "cf.csv")
    assert "split long segments into" in result.stdout
    pieces = read_crazyflie((tmp_path / "cf.csv").read_text())
    assert len(pieces) == 2 * 9 and max(p[1] for p in pieces) <= 7.0
    expect_pieces_match(plan.vehicles[0], pieces, tolerance=1e-7)  # positions of a 120 s flight, t^7 terms


def test_a_piece_duration_that_would_make_millions_of_pieces_is_refused(planned_degree_7):
    # 3 s of flight in pieces of 1 ns: 3e9 pieces; refused before any is made, naming the option.
    result = run("export", planned_degree_7["three_keyframes"], "-f", "crazyflie", "--max-piece-duration", "1e-9",
                 check=False)
    assert result.returncode == 3
    assert "--max-piece-duration" in result.stderr and "more than 100000" in result.stderr


def test_a_team_on_stdout_is_refused(planned):
    _, plan_path = planned["team_swap"]
    result = run("export", plan_path, "-f", "eth-yaml", check=False)
    assert result.returncode == 2 and "give -o FILE" in result.stderr
