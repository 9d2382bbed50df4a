#include "snapplan/bench/report.h"

#include "record_json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

namespace snapplan::bench {

namespace {

using nlohmann::json;

constexpr const char* kBenchFormat = "snapplan.bench/1";

std::string number(double value, const char* format = "%.3g") {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}
std::string number(const std::optional<double>& value, const char* format = "%.3g") {
  return value ? number(*value, format) : "";
}
std::string ms(const std::optional<double>& seconds) { return seconds ? number(*seconds * 1e3) : ""; }
// "ours (thesis)", either part left out when absent.
std::string beside(const std::string& ours, const std::optional<double>& thesis, double unit = 1.0) {
  if (!thesis) return ours;
  return (ours.empty() ? "-" : ours) + " (" + number(*thesis * unit) + ")";
}

// Characters on a terminal: UTF-8 continuation bytes take no column ("§6.3.1").
size_t display_width(const std::string& text) {
  return static_cast<size_t>(
      std::count_if(text.begin(), text.end(), [](char ch) { return (ch & 0xC0) != 0x80; }));
}

// Columns aligned to their widest cell; a column with no cell filled is left out.
class Table {
 public:
  explicit Table(std::vector<std::string> headers) : headers_(std::move(headers)) {}
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  void print(std::ostream& out) const {
    std::vector<size_t> width(headers_.size(), 0);
    std::vector<char> used(headers_.size(), 0);
    for (const auto& row : rows_)
      for (size_t c = 0; c < row.size(); ++c)
        if (!row[c].empty()) used[c] = 1, width[c] = std::max(width[c], display_width(row[c]));
    for (size_t c = 0; c < headers_.size(); ++c) width[c] = std::max(width[c], display_width(headers_[c]));
    auto line = [&](const std::vector<std::string>& cells) {
      std::string text;
      for (size_t c = 0; c < cells.size(); ++c) {
        if (!used[c]) continue;
        text += cells[c] + std::string(width[c] - display_width(cells[c]) + 2, ' ');
      }
      while (!text.empty() && text.back() == ' ') text.pop_back();
      out << text << "\n";
    };
    line(headers_);
    for (const auto& row : rows_) line(row);
  }

 private:
  std::vector<std::string> headers_;
  std::vector<std::vector<std::string>> rows_;
};

std::string spread_ms(const Spread& spread) {
  return number(spread.median * 1e3) + " (" + number(spread.min * 1e3) + "-" + number(spread.max * 1e3) + ")";
}

std::vector<std::string> table_row(const CaseResult& c) {
  const RunRecord* r = c.planned() || c.status == "mixed" ? c.first() : nullptr;
  auto field = [&](auto get) { return r ? get(*r) : std::string(); };
  return {c.name,
          c.figure,
          c.status,
          field([](const RunRecord& x) { return number(x.cost, "%.6g"); }),
          c.runs.empty() ? "" : spread_ms(c.total_s),
          c.runs.empty() ? ""
                         : number(c.median_validation_s * 1e3) + "/" + number(c.median_build_s * 1e3) + "/" +
                               number(c.median_solve_s * 1e3) + "/" + number(c.median_feasibility_s * 1e3) +
                               "/" + number(c.median_clearance_s * 1e3),
          field([](const RunRecord& x) { return std::to_string(x.qp_iterations); }),
          field([](const RunRecord& x) { return x.nodes ? std::to_string(*x.nodes) : ""; }),
          beside(field([](const RunRecord& x) { return number(x.n_q); }), c.thesis.n_q),
          beside(field([](const RunRecord& x) { return number(x.n_p); }), c.thesis.n_p),
          beside(field([](const RunRecord& x) { return number(x.n_k); }), c.thesis.n_k),
          field([](const RunRecord& x) { return number(x.n_c); }),
          beside(field([](const RunRecord& x) { return number(x.n_b); }), c.thesis.n_b),
          beside(field([](const RunRecord& x) { return ms(x.t1_s); }), c.thesis.t1_s, 1e3),
          beside(field([](const RunRecord& x) { return ms(x.t_opt_s); }), c.thesis.t_opt_s, 1e3),
          field([](const RunRecord& x) { return x.gap ? number(*x.gap * 100.0, "%.2g") + "%" : ""; }),
          field([](const RunRecord& x) { return x.verdict.value_or(""); }),
          beside(field([](const RunRecord& x) { return number(x.peak_speed); }), c.thesis.peak_speed),
          beside(field([](const RunRecord& x) { return number(x.peak_tilt_deg); }), c.thesis.peak_tilt_deg),
          c.runs.empty() ? "" : number(c.peak_rss_kb / 1024.0),
          c.service_run ? c.service_status : "",
          c.service_run && c.round_trip_s.max > 0.0 ? spread_ms(c.round_trip_s) : ""};
}

json spread_json(const Spread& spread) {
  return {{"min", spread.min}, {"median", spread.median}, {"max", spread.max}};
}

json thesis_json(ThesisFigures figures) {
  json out = json::object();
  for (const auto& [name, value] : figures.named())
    if (*value) out[name] = **value;
  return out;
}

json case_json(const CaseResult& c) {
  json out = {
      {"name", c.name},     {"figure", c.figure}, {"family", c.family}, {"size", c.size},
      {"source", c.source}, {"status", c.status}, {"error", c.error},   {"thesis", thesis_json(c.thesis)}};
  out["summary"] = {{"total_s", spread_json(c.total_s)},
                    {"validation_s", c.median_validation_s},
                    {"build_s", c.median_build_s},
                    {"solve_s", c.median_solve_s},
                    {"feasibility_s", c.median_feasibility_s},
                    {"clearance_s", c.median_clearance_s},
                    {"peak_rss_kb", c.peak_rss_kb}};
  out["runs"] = json::array();
  for (const RunRecord& run : c.runs) out["runs"].push_back(record_json(run));
  if (c.service_run)
    out["service"] = {{"status", c.service_status},
                      {"error", c.service_error},
                      {"round_trip_s", spread_json(c.round_trip_s)}};
  return out;
}

std::string csv_field(std::string text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char ch : text) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return quoted + "\"";
}

// Least squares slope of log y against log x.
double log_slope(const std::vector<std::pair<double, double>>& points) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(points.size());
  for (const auto& [x, y] : points) {
    sx += std::log(x), sy += std::log(y), sxx += std::log(x) * std::log(x), sxy += std::log(x) * std::log(y);
  }
  const double denominator = n * sxx - sx * sx;
  return denominator > 0.0 ? (n * sxy - sx * sy) / denominator : 0.0;
}

std::map<std::string, std::vector<std::pair<double, double>>> growth_points(
    const std::vector<CaseResult>& cases) {
  std::map<std::string, std::vector<std::pair<double, double>>> points;
  for (const CaseResult& c : cases)
    if (!c.family.empty() && c.status == "optimal" && c.size > 0 && c.median_build_s + c.median_solve_s > 0.0)
      points[c.family].push_back({static_cast<double>(c.size), c.median_build_s + c.median_solve_s});
  return points;
}

// Optimal beats a plan with a gap, which beats no plan.
int status_rank(const std::string& status) {
  if (status == "optimal") return 2;
  return status == "feasible" || status == "timeout" ? 1 : 0;
}

// What changed for one case present in both runs; true when it is a regression.
bool compare_case(const CaseResult& now, const std::string& old_status, const RunRecord& old,
                  double old_median_s, const CompareOptions& options, std::string& line) {
  std::ostringstream text;
  text << now.name << ": ";
  bool regression = false;
  const RunRecord* r = now.first();
  if (now.status != old_status) {
    regression = status_rank(now.status) < status_rank(old_status);
    text << "status " << old_status << " -> " << now.status << (regression ? " REGRESSION" : "") << "; ";
  }
  if (r && r->cost && old.cost) {
    const double change = (*r->cost - *old.cost) / std::max(std::abs(*old.cost), 1e-300);
    if (change > options.cost_tolerance)
      regression = true, text << "cost +" << number(100 * change) << "% REGRESSION; ";
    else if (change < -options.cost_tolerance)
      text << "cost " << number(100 * change) << "%; ";
  }
  auto count = [&](const char* name, std::optional<double> before, std::optional<double> after) {
    if (!before || !after || *before == *after) return;
    const double change = (*after - *before) / std::max(*before, 1.0);
    const bool worse = change > options.count_threshold;
    regression = regression || worse;
    text << name << " " << number(*before, "%.0f") << " -> " << number(*after, "%.0f")
         << (worse ? " REGRESSION" : "") << "; ";
  };
  if (r) {
    count("QP iterations", static_cast<double>(old.qp_iterations), static_cast<double>(r->qp_iterations));
    auto nodes = [](const RunRecord& x) { return x.nodes ? std::optional<double>(*x.nodes) : std::nullopt; };
    count("nodes", nodes(old), nodes(*r));
  }
  if (old_median_s > 0.0 && now.total_s.median > 0.0)
    text << "time x" << number(now.total_s.median / old_median_s) << " (reported, not judged)";
  line = text.str();
  return regression;
}

}  // namespace

void print_table(const SuiteReport& report, std::ostream& out) {
  out << "suite " << report.suite;
  if (!report.description.empty()) out << ": " << report.description;
  out << "\n"
      << report.runs << " run(s) per case, each a one-off plan in a fresh process; times in ms as median "
      << "(min-max); (thesis) beside ours where the thesis reports a number; " << report.settings << "\n\n";
  Table table(
      {"case",     "figure",  "status",   "cost",         "time ms",     "valid/build/solve/feas/check ms",
       "QP it",    "nodes",   "n_q",      "n_p",          "n_k",         "n_c",
       "n_b",      "T1 ms",   "T_opt ms", "gap",          "feasibility", "speed m/s",
       "tilt deg", "peak MB", "service",  "round trip ms"});
  for (const CaseResult& c : report.cases) table.add(table_row(c));
  table.print(out);
  for (const CaseResult& c : report.cases)
    if (!c.error.empty()) out << "  " << c.name << ": " << c.status << ": " << c.error << "\n";
  for (const CaseResult& c : report.cases)
    if (!c.service_error.empty())
      out << "  " << c.name << " (service): " << c.service_status << ": " << c.service_error << "\n";
}

std::string json_text(const SuiteReport& report) {
  json out = {{"format", kBenchFormat}, {"suite", report.suite},       {"description", report.description},
              {"runs", report.runs},    {"settings", report.settings}, {"cases", json::array()}};
  for (const CaseResult& c : report.cases) out["cases"].push_back(case_json(c));
  out["growth"] = json::array();
  for (const GrowthFit& fit : fit_growth(report.cases))
    out["growth"].push_back({{"family", fit.family},
                             {"points", fit.points},
                             {"exponent", fit.exponent},
                             {"last_exponent", fit.last_exponent},
                             {"largest", fit.largest},
                             {"per_unit_s", fit.per_unit_s}});
  return out.dump(2) + "\n";
}

// One case's CSV fields, in the order of csv_text's columns.
std::vector<std::string> csv_row(const CaseResult& c) {
  auto g = [](const std::optional<double>& v) { return number(v, "%.10g"); };
  auto g_ms = [](const std::optional<double>& v) { return v ? number(*v * 1e3, "%.10g") : std::string(); };
  const RunRecord none;
  const RunRecord& r = c.first() ? *c.first() : none;
  const bool runs = c.first() != nullptr;
  std::vector<std::string> fields = {c.name,
                                     c.figure,
                                     c.family,
                                     c.size ? std::to_string(c.size) : "",
                                     c.status,
                                     g(r.cost),
                                     runs ? g(c.total_s.min * 1e3) : "",
                                     runs ? g(c.total_s.median * 1e3) : "",
                                     runs ? g(c.total_s.max * 1e3) : "",
                                     runs ? g(c.median_validation_s * 1e3) : "",
                                     runs ? g(c.median_build_s * 1e3) : "",
                                     runs ? g(c.median_solve_s * 1e3) : "",
                                     runs ? g(c.median_feasibility_s * 1e3) : "",
                                     runs ? g(c.median_clearance_s * 1e3) : "",
                                     runs ? std::to_string(r.qp_iterations) : "",
                                     r.nodes ? std::to_string(*r.nodes) : "",
                                     g(r.n_q),
                                     g(r.n_p),
                                     g(r.n_k),
                                     g(r.n_c),
                                     g(r.n_b),
                                     g(c.thesis.n_b),
                                     g_ms(r.t1_s),
                                     g_ms(c.thesis.t1_s),
                                     g_ms(r.t_opt_s),
                                     g_ms(c.thesis.t_opt_s),
                                     g(r.gap),
                                     r.verdict.value_or(""),
                                     g(r.peak_speed),
                                     g(c.thesis.peak_speed),
                                     g(r.peak_tilt_deg),
                                     g(c.thesis.peak_tilt_deg),
                                     runs ? std::to_string(c.peak_rss_kb) : "",
                                     c.service_status,
                                     c.service_run ? g(c.round_trip_s.median * 1e3) : "",
                                     c.error};
  return fields;
}

std::string csv_text(const SuiteReport& report) {
  std::ostringstream out;
  const char* columns[] = {"name",
                           "figure",
                           "family",
                           "size",
                           "status",
                           "cost",
                           "total_ms_min",
                           "total_ms_median",
                           "total_ms_max",
                           "validation_ms",
                           "build_ms",
                           "solve_ms",
                           "feasibility_ms",
                           "clearance_ms",
                           "qp_iterations",
                           "nodes",
                           "n_q",
                           "n_p",
                           "n_k",
                           "n_c",
                           "n_b",
                           "thesis_n_b",
                           "t1_ms",
                           "thesis_t1_ms",
                           "t_opt_ms",
                           "thesis_t_opt_ms",
                           "gap",
                           "verdict",
                           "peak_speed",
                           "thesis_peak_speed",
                           "peak_tilt_deg",
                           "thesis_peak_tilt_deg",
                           "peak_rss_kb",
                           "service_status",
                           "round_trip_ms_median",
                           "error"};
  for (size_t c = 0; c < std::size(columns); ++c) out << (c ? "," : "") << columns[c];
  out << "\n";
  for (const CaseResult& c : report.cases) {
    const std::vector<std::string> fields = csv_row(c);
    for (size_t f = 0; f < fields.size(); ++f) out << (f ? "," : "") << csv_field(fields[f]);
    out << "\n";
  }
  return out.str();
}

std::vector<GrowthFit> fit_growth(const std::vector<CaseResult>& cases) {
  std::vector<GrowthFit> fits;
  for (const auto& [family, points] : growth_points(cases)) {
    if (points.size() < 2) continue;
    std::vector<std::pair<double, double>> sorted = points;
    std::sort(sorted.begin(), sorted.end());
    const auto& largest = sorted.back();
    fits.push_back({family, static_cast<int>(sorted.size()), log_slope(sorted),
                    log_slope({sorted[sorted.size() - 2], largest}), static_cast<int>(largest.first),
                    largest.second / largest.first});
  }
  return fits;
}

void print_growth(const std::vector<GrowthFit>& fits, std::ostream& out) {
  if (fits.empty()) return;
  out << "\ngrowth of the median build + solve time (least squares on logarithms):\n";
  Table table(
      {"family", "sizes", "exponent", "between the two largest", "largest", "ms per unit at largest"});
  for (const GrowthFit& fit : fits)
    table.add({fit.family, std::to_string(fit.points), number(fit.exponent, "%.2f"),
               number(fit.last_exponent, "%.2f"), std::to_string(fit.largest), number(fit.per_unit_s * 1e3)});
  table.print(out);
}

std::string growth_svg(const std::vector<CaseResult>& cases, const std::vector<GrowthFit>& fits) {
  const auto points = growth_points(cases);
  double x_min = 1e300, x_max = 0, y_min = 1e300, y_max = 0;
  for (const auto& [family, family_points] : points)
    for (const auto& [x, y] : family_points)
      x_min = std::min(x_min, x), x_max = std::max(x_max, x), y_min = std::min(y_min, y),
      y_max = std::max(y_max, y);
  const double width = 640, height = 420, left = 70, right = 150, top = 20, bottom = 50;
  const double lx0 = std::floor(std::log10(std::max(x_min, 1.0))),
               lx1 = std::ceil(std::log10(std::max(x_max, 10.0)));
  const double ly0 = std::floor(std::log10(std::max(y_min, 1e-9))),
               ly1 = std::ceil(std::log10(std::max(y_max, 1e-8)));
  auto px = [&](double x) {
    return left + (std::log10(x) - lx0) / std::max(lx1 - lx0, 1.0) * (width - left - right);
  };
  auto py = [&](double y) {
    return height - bottom - (std::log10(y) - ly0) / std::max(ly1 - ly0, 1.0) * (height - top - bottom);
  };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" "
         "fill=\"white\"/>\n";
  for (double e = lx0; e <= lx1; ++e)
    svg << "<line x1=\"" << px(std::pow(10, e)) << "\" y1=\"" << top << "\" x2=\"" << px(std::pow(10, e))
        << "\" y2=\"" << height - bottom << "\" stroke=\"#ddd\"/><text x=\"" << px(std::pow(10, e))
        << "\" y=\"" << height - bottom + 15 << "\" text-anchor=\"middle\">1e" << e << "</text>\n";
  for (double e = ly0; e <= ly1; ++e)
    svg << "<line x1=\"" << left << "\" y1=\"" << py(std::pow(10, e)) << "\" x2=\"" << width - right
        << "\" y2=\"" << py(std::pow(10, e)) << "\" stroke=\"#ddd\"/><text x=\"" << left - 5 << "\" y=\""
        << py(std::pow(10, e)) + 4 << "\" text-anchor=\"end\">1e" << e << " s</text>\n";
  svg << "<text x=\"" << (left + width - right) / 2 << "\" y=\"" << height - 10
      << "\" text-anchor=\"middle\">size (segments, boxes or vehicles)</text>\n";
  svg << "<text transform=\"translate(14," << (top + height - bottom) / 2
      << ") rotate(-90)\" text-anchor=\"middle\">median build + solve time</text>\n";
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};
  int index = 0;
  for (const auto& [family, family_points] : points) {
    const char* colour = colours[index % 5];
    svg << "<polyline class=\"family\" data-family=\"" << family << "\" fill=\"none\" stroke=\"" << colour
        << "\" stroke-width=\"2\" points=\"";
    for (const auto& [x, y] : family_points) svg << px(x) << "," << py(y) << " ";
    svg << "\"/>\n";
    for (const auto& [x, y] : family_points)
      svg << "<circle cx=\"" << px(x) << "\" cy=\"" << py(y) << "\" r=\"3\" fill=\"" << colour << "\"/>\n";
    std::string label = family;
    for (const GrowthFit& fit : fits)
      if (fit.family == family) label += " (n^" + number(fit.exponent, "%.2f") + ")";
    svg << "<text x=\"" << width - right + 10 << "\" y=\"" << top + 15 + 16 * index << "\" fill=\"" << colour
        << "\">" << label << "</text>\n";
    ++index;
  }
  svg << "</svg>\n";
  return svg.str();
}

namespace {

Comparison compare_runs(const SuiteReport& current, const std::string& baseline,
                        const CompareOptions& options) {
  const json root = json::parse(baseline, nullptr, false);
  if (root.is_discarded() || !root.is_object() || root.value("format", "") != kBenchFormat ||
      !root.contains("cases") || !root["cases"].is_array())
    throw std::invalid_argument(std::string("not a benchmark run (format \"") + kBenchFormat + "\")");
  Comparison comparison;
  std::map<std::string, const json*> old_cases;
  for (const json& c : root["cases"])
    if (c.is_object() && c.contains("name") && c["name"].is_string())
      old_cases[c["name"].get<std::string>()] = &c;
  for (const CaseResult& now : current.cases) {
    const auto found = old_cases.find(now.name);
    if (found == old_cases.end()) {
      comparison.lines.push_back(now.name + ": new (not in the baseline)");
      continue;
    }
    const json& old = *found->second;
    const RunRecord old_run = old.contains("runs") && old["runs"].is_array() && !old["runs"].empty()
                                  ? record_from_json(old["runs"][0])
                                  : RunRecord{};
    double old_median = 0.0;
    if (old.contains("summary") && old["summary"].contains("total_s"))
      old_median = old["summary"]["total_s"].value("median", 0.0);
    std::string line;
    if (compare_case(now, old.value("status", ""), old_run, old_median, options, line))
      ++comparison.regressions;
    comparison.lines.push_back(line);
    old_cases.erase(found);
  }
  for (const auto& [name, c] : old_cases) comparison.lines.push_back(name + ": in the baseline only");
  return comparison;
}

}  // namespace

Comparison compare(const SuiteReport& current, const std::string& baseline, const CompareOptions& options) {
  try {
    return compare_runs(current, baseline, options);
  } catch (const json::exception& e) {  // a field of the wrong type (json::value throws)
    throw std::invalid_argument(std::string("a field of the baseline has the wrong type: ") + e.what());
  }
}

}  // namespace snapplan::bench
