#pragma once
// `snapplan call`: plan a problem file through a snapplan-server over DDS. Built only with the
// service (SNAPPLAN_WITH_SERVICE).
#include "cli_support.h"

namespace snapplan::cli {

Command add_call_command(CLI::App& app);

}  // namespace snapplan::cli
