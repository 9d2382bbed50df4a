// Seeds of fuzz_plan_request: for each problem file given, the serialized request carrying
// it, as a client would send it.
//   fuzz_seeds <request dir> problem.json...
// Problem files that do not read are skipped: they are seeds of fuzz_problem_file only.
// (The plan seeds are plan files in seeds/fuzz_plan_file/, written by `snapplan plan`: making
// them here would build the whole planner with the sanitizers.)
#include "cdr_bytes.h"
#include "snapplan/idl/messages.h"
#include "snapplan/planner/io/problem_file.h"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace snapplan;
  if (argc < 2) {
    std::cerr << "usage: fuzz_seeds <request dir> problem.json...\n";
    return 2;
  }
  const std::filesystem::path requests = argv[1];
  std::filesystem::create_directories(requests);
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path problem_path = argv[i];
    const planner::ProblemReadResult read = planner::read_problem_file(problem_path);
    if (!read.problem) continue;
    const std::string name = problem_path.stem().string();
    idl::Sample<snapplan_msg_PlanRequest> request(&snapplan_msg_PlanRequest_desc);
    idl::fill_request(*read.problem, *request);
    request->request_id = dds_string_dup(name.c_str());
    request->client_id = dds_string_dup("fuzz");
    const std::vector<uint8_t> bytes = fuzz::encode(request.get(), snapplan_msg_PlanRequest_desc);
    std::ofstream(requests / (name + ".cdr"), std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  return 0;
}
