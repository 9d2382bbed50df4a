"""`snapplan plot` rendered in a real browser (Debian's chromium, headless): every example as
HTML and SVG; the picture is not blank, and the drawing holds one path per vehicle and view,
one rectangle per box obstacle and view, and the vehicle's limit lines."""
import html.parser
import json
import shutil
import struct
import subprocess
import zlib

import pytest

from conftest import EXAMPLE_PROBLEMS, snapplan as run

CHROMIUM = shutil.which("chromium")


def chromium(*arguments):
    command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
               "--no-first-run", "--disable-extensions", *arguments]
    return subprocess.run(command, check=True, capture_output=True, text=True, timeout=120)


def png_pixels(path):
    """(width, height, rows of RGB(A) bytes) of an 8-bit RGB or RGBA PNG, unfiltered."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    position, idat, header = 8, b"", None
    while position < len(data):
        length, kind = struct.unpack(">I4s", data[position:position + 8])
        body = data[position + 8:position + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        position += 12 + length
    width, height, depth, colour, *_ = header
    assert depth == 8 and colour in (2, 6)
    channels = 3 if colour == 2 else 4
    raw, stride, rows, previous = zlib.decompress(idat), width * channels, [], bytearray(width * channels)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = previous[i]
            c = previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        previous = line
    return width, height, channels, rows


def coloured_fraction(path):
    width, height, channels, rows = png_pixels(path)
    coloured = 0
    for row in rows[::4]:
        for x in range(0, width * channels, channels * 4):
            if min(row[x:x + 3]) < 200:
                coloured += 1
    return coloured / ((height // 4) * (width // 4))


class Elements(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.found = []

    def handle_starttag(self, tag, attributes):
        self.found.append((tag, dict(attributes).get("class", "")))

    handle_startendtag = handle_starttag

    def count(self, tag, cls):
        return sum(1 for t, c in self.found if t == tag and c == cls)


def expected_counts(problem):
    text = json.loads(problem.read_text())
    boxes = [o for o in text.get("obstacles", []) if "box" in o]
    static = sum(1 for o in boxes if "velocity" not in o and "path" not in o)
    return len(text["vehicles"]), static, len(boxes) - static


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (scripts/install-deps.sh)")
@pytest.mark.parametrize("stem", [p.stem for p in EXAMPLE_PROBLEMS])
def test_every_example_renders_with_its_elements(stem, planned, tmp_path):
    problem, plan = planned[stem]
    page, picture, screenshot = tmp_path / "plan.html", tmp_path / "plan.svg", tmp_path / "plan.png"
    run("plot", plan, "--problem", problem, "-o", page)
    run("plot", plan, "--problem", problem, "-o", picture)
    vehicles, static_boxes, moving_boxes = expected_counts(problem)
    dom = Elements()
    dom.feed(chromium("--dump-dom", page.as_uri()).stdout)  # the DOM after the browser parsed it
    assert dom.count("polyline", "path") == 2 * vehicles  # top and side views
    assert dom.count("rect", "obstacle") == 2 * static_boxes
    assert dom.count("rect", "obstacle moving") == 2 * 3 * moving_boxes  # start, middle, end
    assert dom.count("line", "limit") >= 5 * vehicles  # thrust (2), tilt, body rates (2), rotors (2)
    assert dom.count("circle", "keyframe") >= 4 * vehicles
    for source in (page, picture):
        chromium(f"--screenshot={screenshot}", "--window-size=1200,1900", source.as_uri())
        fraction = coloured_fraction(screenshot)
        assert 0.02 < fraction < 0.9, (source.name, fraction)  # drawn, and not a black page


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (scripts/install-deps.sh)")
def test_moving_obstacles_hulls_polytopes_and_infeasible_stretches(tmp_path):
    problem = {
        "format": "snapplan.problem/1",
        "vehicles": [{"id": "quad", "keyframes": [{"t": 0, "position": [0, 0, 1]}, {"t": 0.5, "position": [2, 0, 1]},
                                                  {"t": 1.0, "position": [4, 0, 1]}],
                      "polytopes": [{"segment": 1, "A": [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
                                     "b": [4.5, -1.5, 0.5, 0.5, 2, 0]}]}],
        "obstacles": [{"id": "mover", "box": {"min": [1.8, 2, 0], "max": [2.2, 2.4, 2]}, "velocity": [0, 0.2, 0]},
                      {"id": "hull", "vertices": [[3, -2, 0], [3.4, -2, 0], [3.2, -1.6, 0], [3.2, -1.8, 2]]}],
    }
    source = tmp_path / "problem.json"
    source.write_text(json.dumps(problem))
    plan, page = tmp_path / "plan.json", tmp_path / "plan.html"
    run("plan", source, "-o", plan, "-q")
    run("plot", plan, "--problem", source, "-o", page)
    dom = Elements()
    dom.feed(chromium("--dump-dom", page.as_uri()).stdout)
    assert dom.count("rect", "obstacle moving") == 6
    assert dom.count("polygon", "obstacle") == 2  # the hull, in each view
    assert dom.count("polygon", "polytope") == 2
    assert dom.count("circle", "collision-step") > 0
    assert dom.count("rect", "infeasible") > 0  # 4 m in 1 s from rest: past the hummingbird's limits


def test_plot_needs_a_plan(planned, tmp_path):
    problem, _ = planned["three_keyframes"]
    result = run("plot", problem, "-o", tmp_path / "x.svg", check=False)
    assert result.returncode == 2 and "this is a problem file" in result.stderr
