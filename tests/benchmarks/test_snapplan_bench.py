#!/usr/bin/env python3
"""snapplan-bench end to end, with real processes: the thesis suite and its table, the
comparison with a baseline (quiet on a re-run, exit 6 on a planted regression), bad input as
rows, a hung run killed, and the same suite through a real snapplan-server (and through no
server at all).

Run by CTest: test_snapplan_bench.py BENCH SERVER CLI SOURCE_DIR
"""
import json
import pathlib
import signal
import subprocess
import sys
import tempfile
import time
import unittest

BENCH, SERVER, CLI, SOURCE = sys.argv[1:5]
SOURCE = pathlib.Path(SOURCE).resolve()
THESIS = SOURCE / "benchmarks" / "suites" / "thesis"
# Domain 232, the last: the service tests use 1-219 and bench_service 220-231, so tests that
# CTest runs at the same time never meet (and no server of theirs answers here).
DOMAIN = 232


def bench(*args, timeout=300):
    return subprocess.run([BENCH, "--quiet", *map(str, args)], capture_output=True, text=True, timeout=timeout)


class ThesisSuite(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.folder = tempfile.TemporaryDirectory()
        cls.json_path = pathlib.Path(cls.folder.name) / "thesis.json"
        cls.csv_path = pathlib.Path(cls.folder.name) / "thesis.csv"
        cls.completed = bench("--suite", "thesis", "--runs", 1, "--json", cls.json_path, "--csv", cls.csv_path)
        cls.results = json.loads(cls.json_path.read_text())

    def test_every_case_plans_to_its_optimum(self):
        self.assertEqual(self.completed.returncode, 0, self.completed.stderr)
        statuses = {c["name"]: c["status"] for c in self.results["cases"]}
        self.assertEqual(len(statuses), 9)
        self.assertEqual(set(statuses.values()), {"optimal"}, statuses)

    def test_the_table_shows_the_thesis_beside_ours(self):
        table = self.completed.stdout
        for thesis_number in ["(208)", "(270)", "(300)", "(324)", "(420)", "(3.5e+04)", "(3.6)", "(60)"]:
            self.assertIn(thesis_number, table)
        header = next(line for line in table.splitlines() if line.startswith("case"))
        for column in ["n_b", "T1 ms", "T_opt ms", "QP it", "nodes", "gap", "peak MB", "valid/build/solve/feas/check ms"]:
            self.assertIn(column, header)

    def test_a_run_reports_what_the_planner_reports(self):
        # An independent route to the same numbers: `snapplan plan` of the same file.
        for case in self.results["cases"]:
            plan_path = pathlib.Path(self.folder.name) / (case["name"] + ".plan.json")
            done = subprocess.run([CLI, "plan", case["source"], "-q", "-o", plan_path], capture_output=True, text=True)
            self.assertEqual(done.returncode, 0, done.stderr)
            plan = json.loads(plan_path.read_text())
            run = case["runs"][0]
            expected = plan["team"]["weighted_cost"] if "team" in plan else plan["cost"]
            self.assertAlmostEqual(run["cost"], expected, delta=1e-9 * abs(expected), msg=case["name"])
            phases = run["validation_s"] + run["build_s"] + run["solve_s"] + run["feasibility_s"] + run["clearance_s"]
            self.assertAlmostEqual(phases, run["total_s"], delta=1e-9)
            self.assertGreater(run["peak_rss_kb"], 1000)
            if "t1_s" in run:
                self.assertLessEqual(run["t1_s"], run["t_opt_s"])
                self.assertLessEqual(run["gap"], 1e-6)  # the default relative gap: proven optimal

    def test_the_csv_has_one_row_per_case(self):
        lines = self.csv_path.read_text().splitlines()
        self.assertEqual(len(lines), 10)
        self.assertTrue(lines[0].startswith("name,figure,family,size,status,cost"))


class Compare(unittest.TestCase):
    SUITE = [THESIS / "fig_7_2b_four_boxes.json", SOURCE / "examples" / "team_swap.json",
             SOURCE / "examples" / "three_keyframes.json"]

    def test_quiet_on_a_rerun_and_exit_6_on_a_planted_regression(self):
        with tempfile.TemporaryDirectory() as folder:
            baseline = pathlib.Path(folder) / "baseline.json"
            first = bench("--suite", *self.SUITE, "--runs", 2, "--json", baseline)
            self.assertEqual(first.returncode, 0, first.stderr)
            again = bench("--suite", *self.SUITE, "--runs", 2, "--compare", baseline)
            self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
            self.assertIn("0 regression(s)", again.stdout)
            # The worse branching rule explores more nodes on Fig. 7.2(b): a regression in counts.
            worse = bench("--suite", *self.SUITE, "--runs", 1, "--branching", "first-violated", "--compare", baseline)
            self.assertEqual(worse.returncode, 6, worse.stdout + worse.stderr)
            flagged = [line for line in worse.stdout.splitlines() if "REGRESSION" in line]
            self.assertTrue(any(line.strip().startswith("fig_7_2b_four_boxes: ") and "nodes" in line
                                for line in flagged), worse.stdout)

    def test_a_baseline_that_is_not_a_run_is_refused(self):
        bad = bench("--suite", SOURCE / "examples" / "three_keyframes.json", "--runs", 1,
                    "--compare", SOURCE / "examples" / "three_keyframes.json")
        self.assertEqual(bad.returncode, 2)
        self.assertIn("not a benchmark run", bad.stderr)


class BadInput(unittest.TestCase):
    def test_missing_and_invalid_problems_are_rows(self):
        with tempfile.TemporaryDirectory() as folder:
            suite = pathlib.Path(folder) / "suite.json"
            suite.write_text(json.dumps({"format": "snapplan.suite/1", "name": "bad", "cases": [
                {"problem": "absent.json"},
                {"problem": str(SOURCE / "tests" / "support" / "bad_problems" / "unknown_model.json")},
                {"problem": str(SOURCE / "examples" / "three_keyframes.json")}]}))
            run = bench("--suite", suite, "--runs", 2, "--json", pathlib.Path(folder) / "o.json")
            self.assertEqual(run.returncode, 0, run.stderr)
            cases = {c["name"]: c for c in json.loads((pathlib.Path(folder) / "o.json").read_text())["cases"]}
            self.assertEqual(cases["absent"]["status"], "missing")
            self.assertEqual(cases["unknown_model"]["status"], "invalid")
            self.assertIn("vehicles[0].model", cases["unknown_model"]["error"])
            self.assertEqual(cases["three_keyframes"]["status"], "optimal")
            self.assertEqual(len(cases["three_keyframes"]["runs"]), 2)
            self.assertIn("missing problem file", run.stdout)

    def test_a_run_past_its_limit_is_killed_once_and_the_suite_goes_on(self):
        # Fig. 7.3's proof takes about half a second here; 50 ms is far below it.
        slow = SOURCE / "examples" / "team_fig_7_3_three_through_a_gap.json"
        with tempfile.TemporaryDirectory() as folder:
            out = pathlib.Path(folder) / "o.json"
            run = bench("--suite", slow, "--runs", 3, "--case-timeout", 0.05, "--json", out)
            self.assertEqual(run.returncode, 0, run.stderr)
            case = json.loads(out.read_text())["cases"][0]
            self.assertEqual(case["status"], "hung")
            self.assertEqual(len(case["runs"]), 1)
            self.assertIn("killed", case["error"])

    def test_a_malformed_suite_names_the_field(self):
        with tempfile.TemporaryDirectory() as folder:
            suite = pathlib.Path(folder) / "suite.json"
            suite.write_text('{"format": "snapplan.suite/1", "cases": [{"problem": "a.json", "runs": 3}]}')
            run = bench("--suite", suite)
            self.assertEqual(run.returncode, 2)
            self.assertIn("cases[0].runs: unknown field", run.stderr)


class Service(unittest.TestCase):
    SUITE = [SOURCE / "examples" / "three_keyframes.json", THESIS / "fig_7_2b_four_boxes.json"]

    def test_no_server_is_a_row_and_the_run_goes_on(self):
        run = bench("--suite", *self.SUITE, "--runs", 1, "--service", DOMAIN, "--service-timeout", 1)
        self.assertEqual(run.returncode, 0, run.stderr)
        rows = [line for line in run.stdout.splitlines() if line.startswith(("three_keyframes", "fig_7_2b"))]
        self.assertEqual(len(rows), 2)
        for row in rows:
            self.assertIn("optimal", row)   # offline
            self.assertIn("no reply", row)  # through the service

    def test_round_trips_through_a_real_server(self):
        server = subprocess.Popen([SERVER, "--domain", str(DOMAIN), "--server-id", "bench-test", "--workers", "1"],
                                  stderr=subprocess.DEVNULL)
        try:
            time.sleep(0.5)
            with tempfile.TemporaryDirectory() as folder:
                out = pathlib.Path(folder) / "service.json"
                run = bench("--suite", *self.SUITE, "--runs", 3, "--service", DOMAIN, "--service-timeout", 20,
                            "--json", out)
                self.assertEqual(run.returncode, 0, run.stderr)
                for case in json.loads(out.read_text())["cases"]:
                    self.assertEqual(case["service"]["status"], "optimal", case)
                    trips = case["service"]["round_trip_s"]
                    self.assertGreater(trips["min"], 0.0)
                    self.assertLessEqual(trips["min"], trips["median"])
                    self.assertLessEqual(trips["median"], trips["max"])
                self.assertIn("round trip ms", run.stdout)
        finally:
            server.send_signal(signal.SIGTERM)
            try:
                server.wait(timeout=10)
            except subprocess.TimeoutExpired:
                server.kill()
                server.wait()


class Scaling(unittest.TestCase):
    def test_growth_exponents_and_the_plot(self):
        with tempfile.TemporaryDirectory() as folder:
            svg = pathlib.Path(folder) / "growth.svg"
            run = bench("--suite", "scaling", "--max-size", 10, "--runs", 1, "--svg", svg)
            self.assertEqual(run.returncode, 0, run.stderr)
            self.assertIn("growth of the median build + solve time", run.stdout)
            for family in ["chain", "corridor", "boxes", "team"]:
                self.assertIn('data-family="%s"' % family, svg.read_text())
                self.assertTrue(any(line.startswith(family + " ") for line in run.stdout.split("growth")[1].splitlines()),
                                family)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
