#include "snapplan/planner/io/output_file.h"

#include <fstream>
#include <iostream>

namespace snapplan::planner {

bool write_output(const std::string& path, std::string_view text) {
  if (path == "-") {
    std::cout << text;
    return static_cast<bool>(std::cout);
  }
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) std::cerr << "cannot write " << path << "\n";
  return static_cast<bool>(out);
}

}  // namespace snapplan::planner
