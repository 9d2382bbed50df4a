#pragma once
// A run's record as JSON: what a child process sends back, and the runs in the runner's
// JSON output (the same text, so a baseline file reads back what was measured).
#include "snapplan/bench/run_record.h"

#include <nlohmann/json.hpp>

namespace snapplan::bench {

nlohmann::json record_json(const RunRecord& record);
RunRecord record_from_json(const nlohmann::json& json);  // missing fields keep their defaults

}  // namespace snapplan::bench
