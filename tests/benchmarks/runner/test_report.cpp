// The runner's reports: spreads, growth fits against exact power laws, and the comparison
// with a baseline (counts judged, times never), through the JSON the runner writes.
#include "snapplan/bench/report.h"

#include <gtest/gtest.h>

#include <cmath>

namespace snapplan::bench {
namespace {

CaseResult optimal_case(const std::string& name, long nodes, double cost, double seconds) {
  CaseResult c;
  c.name = name;
  c.status = "optimal";
  RunRecord run;
  run.status = "optimal";
  run.cost = cost;
  run.nodes = nodes;
  run.qp_iterations = 10 * nodes;
  run.total_s = run.solve_s = seconds;  // no build time: the fit sees `seconds`
  c.runs.push_back(run);
  c.total_s = Spread::of({seconds});
  c.median_solve_s = seconds;
  return c;
}

SuiteReport report_of(std::vector<CaseResult> cases) {
  return {"test", "", 1, "branching most-violated", cases};
}

TEST(Spread, MinMedianMax) {
  const Spread odd = Spread::of({3.0, 1.0, 2.0});
  EXPECT_EQ(odd.min, 1.0);
  EXPECT_EQ(odd.median, 2.0);
  EXPECT_EQ(odd.max, 3.0);
  EXPECT_EQ(Spread::of({4.0, 1.0, 2.0, 3.0}).median, 2.5);
  EXPECT_EQ(Spread::of({}).max, 0.0);
}

// t = 3e-6 n² exactly: the exponent is 2 to rounding; a timeout (the limit, not the growth)
// and another family stay out of the fit.
TEST(FitGrowth, RecoversAnExactPowerLaw) {
  std::vector<CaseResult> cases;
  for (int n : {2, 10, 100, 1000}) {
    CaseResult c = optimal_case("chain_" + std::to_string(n), 0, 1.0, 3e-6 * n * n);
    c.family = "chain";
    c.size = n;
    cases.push_back(c);
  }
  CaseResult stopped = optimal_case("chain_5000", 0, 1.0, 10.0);
  stopped.family = "chain";
  stopped.size = 5000;
  stopped.status = "timeout";
  cases.push_back(stopped);
  CaseResult lonely = optimal_case("team_2", 0, 1.0, 0.1);
  lonely.family = "team";
  lonely.size = 2;
  cases.push_back(lonely);  // one size: no fit
  const std::vector<GrowthFit> fits = fit_growth(cases);
  ASSERT_EQ(fits.size(), 1u);
  EXPECT_EQ(fits[0].family, "chain");
  EXPECT_EQ(fits[0].points, 4);
  EXPECT_NEAR(fits[0].exponent, 2.0, 1e-12);
  EXPECT_NEAR(fits[0].last_exponent, 2.0, 1e-12);
  EXPECT_EQ(fits[0].largest, 1000);
  EXPECT_NEAR(fits[0].per_unit_s, 3e-3, 1e-15);
  const std::string svg = growth_svg(cases, fits);
  EXPECT_NE(svg.find("data-family=\"chain\""), std::string::npos);
  // A point per size solved to optimality: four of the chain (the timeout left out), one of the team.
  size_t points = 0;
  for (size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1)) ++points;
  EXPECT_EQ(points, 5u);
}

TEST(Compare, QuietOnTheSameCountsWhateverTheTimes) {
  const SuiteReport before =
      report_of({optimal_case("a", 100, 5.0, 0.010), optimal_case("b", 0, 7.0, 0.002)});
  const SuiteReport after = report_of({optimal_case("a", 100, 5.0, 0.090), optimal_case("b", 0, 7.0, 0.001)});
  const Comparison comparison = compare(after, json_text(before), {});
  EXPECT_EQ(comparison.regressions, 0);
  ASSERT_EQ(comparison.lines.size(), 2u);
  EXPECT_NE(comparison.lines[0].find("time x9"), std::string::npos) << comparison.lines[0];
}

TEST(Compare, CatchesMoreNodesAHigherCostAndAWorseStatus) {
  const SuiteReport before =
      report_of({optimal_case("nodes", 100, 5.0, 0.01), optimal_case("cost", 10, 5.0, 0.01),
                 optimal_case("status", 10, 5.0, 0.01), optimal_case("better", 100, 5.0, 0.01),
                 optimal_case("gone", 1, 1.0, 0.01)});
  CaseResult worse_status = optimal_case("status", 10, 5.0, 0.01);
  worse_status.status = worse_status.runs[0].status = "timeout";
  const SuiteReport after =
      report_of({optimal_case("nodes", 111, 5.0, 0.01), optimal_case("cost", 10, 5.0001, 0.01), worse_status,
                 optimal_case("better", 50, 4.0, 0.01), optimal_case("new", 1, 1.0, 0.01)});
  const Comparison comparison = compare(after, json_text(before), {.count_threshold = 0.10});
  EXPECT_EQ(comparison.regressions, 3);
  for (const std::string& line : comparison.lines) {
    const bool flagged = line.find("REGRESSION") != std::string::npos;
    const bool expected =
        line.rfind("nodes:", 0) == 0 || line.rfind("cost:", 0) == 0 || line.rfind("status:", 0) == 0;
    EXPECT_EQ(flagged, expected) << line;
  }
  // 10 % more nodes is within a 10 % threshold.
  EXPECT_EQ(compare(report_of({optimal_case("nodes", 110, 5.0, 0.01)}), json_text(before), {}).regressions,
            0);
}

TEST(Compare, RefusesWhatIsNotABenchmarkRun) {
  const SuiteReport report = report_of({optimal_case("a", 1, 1.0, 0.01)});
  EXPECT_THROW(compare(report, "{\"format\": \"snapplan.plan/1\"}", {}), std::invalid_argument);
  EXPECT_THROW(compare(report, "not json", {}), std::invalid_argument);
  // A run whose fields have the wrong types is refused the same way, not an internal error.
  EXPECT_THROW(compare(report, R"({"format": "snapplan.bench/1", "cases": [{"name": "a", "status": 7,
                                  "runs": [{"qp_iterations": "many"}]}]})",
                       {}),
               std::invalid_argument);
}

TEST(CsvText, QuotesFieldsWithCommasAndQuotes) {
  CaseResult c = optimal_case("a", 1, 1.0, 0.01);
  c.figure = "Fig. 7.2(b), \"reconstructed\"";
  const std::string csv = csv_text(report_of({c}));
  EXPECT_NE(csv.find(",\"Fig. 7.2(b), \"\"reconstructed\"\"\","), std::string::npos) << csv;
  // The row has as many fields as the header (commas outside quotes).
  auto fields = [](const std::string& line) {
    size_t count = 1;
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') quoted = !quoted;
      if (ch == ',' && !quoted) ++count;
    }
    return count;
  };
  const size_t end_of_header = csv.find('\n');
  const std::string header = csv.substr(0, end_of_header);
  const std::string row =
      csv.substr(end_of_header + 1, csv.find('\n', end_of_header + 1) - end_of_header - 1);
  EXPECT_EQ(fields(header), 36u);
  EXPECT_EQ(fields(row), fields(header)) << row;
}

}  // namespace
}  // namespace snapplan::bench
