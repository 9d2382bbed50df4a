// solve_with_ipopt in a build without Ipopt (SNAPPLAN_WITH_IPOPT=OFF): the planner chooses
// the active set for `auto`, so only an explicit request for Ipopt arrives here.
#include "snapplan/solvers/ipopt_qp.h"

namespace snapplan::solvers {

namespace {

QpResult absent() {
  QpResult result;
  result.status = QpStatus::kNumericalFailure;
  result.message =
      "this snapplan was built without Ipopt (SNAPPLAN_WITH_IPOPT=OFF): use the active-set backend";
  return result;
}

}  // namespace

bool IpoptQpOptions::valid(std::string* why) const {
  if (why) *why = absent().message;
  return false;
}

QpResult solve_with_ipopt(const SparseQp&, const IpoptQpOptions&) { return absent(); }
QpResult solve_with_ipopt(const DenseQp&, const IpoptQpOptions&) { return absent(); }

}  // namespace snapplan::solvers
