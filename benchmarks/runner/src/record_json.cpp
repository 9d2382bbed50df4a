#include "record_json.h"

#include <array>
#include <utility>

namespace snapplan::bench {

namespace {

using nlohmann::json;

// The record's optional numbers, by their JSON names.
template <typename Record>
auto optional_fields(Record& r) {
  return std::array<std::pair<const char*, decltype(&r.cost)>, 11>{{{"cost", &r.cost},
                                                                    {"n_q", &r.n_q},
                                                                    {"n_p", &r.n_p},
                                                                    {"n_k", &r.n_k},
                                                                    {"n_c", &r.n_c},
                                                                    {"n_b", &r.n_b},
                                                                    {"t1_s", &r.t1_s},
                                                                    {"t_opt_s", &r.t_opt_s},
                                                                    {"gap", &r.gap},
                                                                    {"peak_speed", &r.peak_speed},
                                                                    {"peak_tilt_deg", &r.peak_tilt_deg}}};
}

template <typename Record>
auto time_fields(Record& r) {
  return std::array<std::pair<const char*, decltype(&r.total_s)>, 6>{{{"total_s", &r.total_s},
                                                                      {"validation_s", &r.validation_s},
                                                                      {"build_s", &r.build_s},
                                                                      {"solve_s", &r.solve_s},
                                                                      {"feasibility_s", &r.feasibility_s},
                                                                      {"clearance_s", &r.clearance_s}}};
}

}  // namespace

json record_json(const RunRecord& record) {
  json out = {{"status", record.status},
              {"message", record.message},
              {"qp_iterations", record.qp_iterations},
              {"segments", record.segments},
              {"peak_rss_kb", record.peak_rss_kb}};
  for (const auto& [name, field] : time_fields(record)) out[name] = *field;
  for (const auto& [name, field] : optional_fields(record))
    if (*field) out[name] = **field;
  if (record.nodes) out["nodes"] = *record.nodes;
  if (record.verdict) out["verdict"] = *record.verdict;
  return out;
}

RunRecord record_from_json(const json& in) {
  RunRecord record;
  record.status = in.value("status", "");
  record.message = in.value("message", "");
  record.qp_iterations = in.value("qp_iterations", 0L);
  record.segments = in.value("segments", 0);
  record.peak_rss_kb = in.value("peak_rss_kb", 0L);
  for (const auto& [name, field] : time_fields(record)) *field = in.value(name, 0.0);
  for (const auto& [name, field] : optional_fields(record))
    if (in.contains(name) && in[name].is_number()) *field = in[name].get<double>();
  if (in.contains("nodes") && in["nodes"].is_number()) record.nodes = in["nodes"].get<long>();
  if (in.contains("verdict") && in["verdict"].is_string()) record.verdict = in["verdict"].get<std::string>();
  return record;
}

}  // namespace snapplan::bench
