#pragma once
// A plan in the formats of the tools around us (`snapplan export`, docs/file-formats.md):
//
//  - crazyflie: the Crazyflie firmware's / Crazyswarm uav_trajectories' polynomial CSV, one
//    file per vehicle: "Duration,x^0,…,x^7,y^0,…,y^7,z^0,…,z^7,yaw^0,…,yaw^7", one row per
//    piece, ascending power-basis coefficients in local time. Exact when n_p ≤ 8 (padded with
//    zeros); otherwise each segment is refitted to degree 7 (refit_monomial: least squares
//    keeping position, velocity and acceleration at both ends, so the chain stays C²), split
//    into 2, 4, … 64 equal pieces until the worst deviation, measured densely, is within
//    `max_deviation`; beyond that the export is refused. The deviation is reported. Pieces
//    longer than `max_piece_duration` are split exactly (shifted_monomial), refused when that
//    would make more than 100000 pieces for a vehicle (counted before any is made). The firmware's
//    4 KB trajectory memory holds 31 pieces (132 bytes each): more are written but flagged.
//  - eth-yaml: ETH mav_trajectory_generation's segments, one file per vehicle:
//    segments: [{N, D: 4, time: duration in ns, coefficients: [x, y, z, yaw] ascending}].
//  - monomial-json: every vehicle's segments with t0, t1 and ascending power-basis
//    coefficients in local time, format "snapplan.monomial/1".
//  - csv: the same as one table, "vehicle,t0,duration,x^0,…,yaw^{n−1}".
#include "snapplan/planner/model/plan.h"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace snapplan::planner {

enum class ExportFormat { kCrazyflie, kEthYaml, kMonomialJson, kCsv };
std::optional<ExportFormat> export_format_named(std::string_view name);  // "crazyflie", …
inline constexpr std::string_view kExportFormatNames = "crazyflie, eth-yaml, monomial-json, csv";
inline constexpr std::string_view kMonomialFormat = "snapplan.monomial/1";
inline constexpr int kCrazyflieMemoryPieces = 31;  // 4096 bytes / sizeof(poly4d) = 132

struct ExportOptions {
  double max_deviation = 1e-3;  // m (and rad for yaw): crazyflie refits beyond this are refused
  // crazyflie: the firmware's compressed trajectories store a piece's duration as 16-bit
  // milliseconds, so no piece is longer than 65.535 s.
  double max_piece_duration = 65.535;
  int deviation_samples = 1000;  // per segment, for the refit's dense deviation check
};

struct ExportedFile {
  std::string vehicle;  // empty: the file holds every vehicle
  std::string text;
};

struct ExportResult {
  std::vector<ExportedFile> files;  // empty when refused
  std::string error;                // why it was refused
  // crazyflie: segments refitted to degree 7 and the pieces their splitting added, the worst
  // |refit − plan| of position (m) and yaw (rad) over the dense check, pieces added by
  // splitting long ones, and the most pieces of one vehicle.
  int refitted_segments = 0, refit_pieces = 0;
  double position_deviation = 0.0, yaw_deviation = 0.0;
  int split_pieces = 0;
  int most_pieces = 0;

  bool ok() const { return error.empty(); }
};

ExportResult export_plan(const Plan& plan, ExportFormat format, const ExportOptions& options = {});

}  // namespace snapplan::planner
