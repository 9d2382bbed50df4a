#pragma once
// Writing a command's output: to a file, or to stdout for "-" (snapplan, snapplan-bench).
#include <string>
#include <string_view>

namespace snapplan::planner {

// False, after saying so on stderr, when the file cannot be written.
bool write_output(const std::string& path, std::string_view text);

}  // namespace snapplan::planner
