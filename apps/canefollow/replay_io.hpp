#pragma once
// The readers of `canefollow replay` (replay_command.cpp): a trial's log.csv and
// detections.csv (spec/interfaces.md) parsed from their text. Pure functions over text: no
// files, no globals, time linear in the input, only the standard library (a fuzz harness can
// compile this file alone). What cannot be replayed throws ReplayInputError naming the file,
// line, column and value; what can be skipped is skipped and counted.
//
// Refused: no header, a missing or repeated required column, a row with more or fewer cells
// than the header (except a last row cut short), a cell that is not a number (or, where an
// integer is due, not an integer), an infinite or out-of-range number, a NaN where a value
// must exist, log.csv's t_s not increasing, detections.csv's tick_t_s going backwards, a
// capture time after its tick.
// Skipped and counted: blank lines, a last row cut short (a run killed mid-write: the row
// has fewer cells and no line end), NaN wheel speeds in log.csv (read as 0).
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace canefollow {

/// A damaged replay input: what() is one line "FILE:LINE: column COLUMN: 'VALUE' WHY".
class ReplayInputError : public std::runtime_error {
 public:
  ReplayInputError(std::string file, std::size_t line, std::string column, std::string value,
                   const std::string& why);
  const std::string& file() const { return file_; }
  /// 1-based (the header is line 1).
  std::size_t line() const { return line_; }
  /// Empty when the row as a whole is at fault.
  const std::string& column() const { return column_; }
  /// The offending cell, shortened and with control characters escaped (printable on one line).
  const std::string& value() const { return value_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string column_;
  std::string value_;
};

/// One tick of log.csv: what replay needs of it.
struct ReplayLogRow {
  double t_s = 0.0;                      // finite, strictly increasing from row to row
  std::array<double, 4> meas_w_radps{};  // finite (a NaN in the file is read as 0, counted)
  std::array<double, 3> true_phc{};      // x_m, y_m, theta_rad; NaN: no ground truth
  std::array<double, 3> true_body{};     // x_m, y_m, theta_rad; NaN: no ground truth
};

struct ReplayLog {
  std::vector<ReplayLogRow> rows;
  std::size_t blank_lines = 0;
  bool torn_last_row = false;        // the last line was cut short (no line end, too few cells)
  std::size_t nan_wheel_speeds = 0;  // wheel-speed cells that were NaN, read as 0
};

/// One row of detections.csv: a (camera, tag) detection with its raw pixel corners.
struct ReplayDetection {
  double t_s = 0.0;              // capture time, finite, not after tick_t_s
  double tick_t_s = 0.0;         // the tick that used it (log.csv's t_s), finite, never decreasing
  int camera = 0;                // >= 0 (the configuration decides whether it exists)
  int tag_id = 0;                // >= 0
  int hamming = 0;               // >= 0
  double decision_margin = 0.0;  // finite
  std::array<double, 8> corners_px{};  // u0, v0, .. u3, v3; finite, |value| <= kMaxPixel
  static constexpr double kMaxPixel = 1e6;
};

struct ReplayDetections {
  std::vector<ReplayDetection> rows;
  std::size_t blank_lines = 0;
  bool torn_last_row = false;
};

/// Parses log.csv's text; `file` names it in errors. Throws ReplayInputError (only) for what
/// cannot be replayed, and std::bad_alloc when memory runs out.
ReplayLog parse_replay_log(std::string_view text, std::string_view file = "log.csv");
/// Parses detections.csv's text; as parse_replay_log.
ReplayDetections parse_replay_detections(std::string_view text,
                                         std::string_view file = "detections.csv");

}  // namespace canefollow
