#include "replay_io.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>
#include <utility>

namespace canefollow {

namespace {

/// The cell as it goes into a message: at most 40 characters, control and non-ASCII bytes
/// as \xNN, so the message stays one printable line whatever the file holds.
std::string printable(std::string_view v) {
  constexpr std::size_t kMaxShown = 40;
  constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i == kMaxShown) {
      out += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(v[i]);
    if (u < 0x20 || u >= 0x7f || u == '\'' || u == '\\') {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    } else {
      out += static_cast<char>(u);
    }
  }
  return out;
}

std::string compose(const std::string& file, std::size_t line, const std::string& column,
                    const std::string& value, const std::string& why) {
  std::string s = file + ":" + std::to_string(line) + ": ";
  if (!column.empty()) s += "column " + column + ": '" + value + "' ";
  return s + why;
}

/// The lines of a text: split at '\n', a trailing '\r' removed; numbered from 1.
class Lines {
 public:
  explicit Lines(std::string_view text) : rest_(text) {}
  bool next(std::string_view& line, bool& terminated) {
    if (rest_.empty()) return false;
    const std::size_t nl = rest_.find('\n');
    terminated = nl != std::string_view::npos;
    line = rest_.substr(0, nl);
    rest_ = terminated ? rest_.substr(nl + 1) : std::string_view{};
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++number_;
    return true;
  }
  std::size_t number() const { return number_; }

 private:
  std::string_view rest_;
  std::size_t number_ = 0;
};

void split_cells(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      cells.push_back(line.substr(start));
      return;
    }
    cells.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

/// A CSV text read row by row against its header; every error names the file and line.
class CsvReader {
 public:
  CsvReader(std::string_view text, std::string_view file) : lines_(text), file_(file) {
    std::string_view line;
    bool terminated = false;
    if (!lines_.next(line, terminated)) fail_row(1, "the file is empty (no header line)");
    if (line.empty()) fail_row(1, "the header line is empty");
    split_cells(line, header_);
  }

  /// The index of a required column.
  std::size_t col(std::string_view name) const {
    std::size_t found = header_.size();
    for (std::size_t i = 0; i < header_.size(); ++i) {
      if (header_[i] != name) continue;
      if (found != header_.size())
        fail_row(1, "column '" + std::string(name) + "' appears twice in the header");
      found = i;
    }
    if (found == header_.size()) fail_row(1, "no column '" + std::string(name) + "' in the header");
    return found;
  }

  /// The next row with one cell per header column; false at the end. Blank lines are
  /// skipped; a last line without a line end and with too few cells (cut short) ends the
  /// rows; any other row of the wrong width is refused.
  bool next() {
    std::string_view line;
    bool terminated = false;
    while (lines_.next(line, terminated)) {
      if (line.empty()) {
        ++blank_lines_;
        continue;
      }
      split_cells(line, cells_);
      if (cells_.size() == header_.size()) return true;
      if (!terminated && cells_.size() < header_.size()) {
        torn_last_row_ = true;
        return false;
      }
      fail_row(lines_.number(), "the row has " + std::to_string(cells_.size()) +
                                    " cells; the header has " + std::to_string(header_.size()));
    }
    return false;
  }

  /// A decimal number; NaN ("nan") only where `nan_ok`.
  double number(std::size_t c, bool nan_ok) const {
    const std::string_view cell = cells_[c];
    double v = 0.0;
    const char* end = cell.data() + cell.size();
    const auto [ptr, ec] = std::from_chars(cell.data(), end, v);
    const char* allowed = nan_ok ? " (allowed: a finite decimal number, or nan)"
                                 : " (allowed: a finite decimal number)";
    if (ec == std::errc::result_out_of_range) fail(c, std::string("is out of range") + allowed);
    if (ec != std::errc{} || ptr != end) fail(c, std::string("is not a number") + allowed);
    if (std::isnan(v)) {
      if (!nan_ok) fail(c, std::string("is NaN where a value is needed") + allowed);
      return std::numeric_limits<double>::quiet_NaN();
    }
    if (!std::isfinite(v)) fail(c, std::string("is not finite") + allowed);
    return v;
  }

  /// A decimal integer >= lo.
  int integer(std::size_t c, int lo) const {
    const std::string_view cell = cells_[c];
    int v = 0;
    const char* end = cell.data() + cell.size();
    const auto [ptr, ec] = std::from_chars(cell.data(), end, v);
    const std::string allowed = " (allowed: an integer >= " + std::to_string(lo) + ")";
    if (ec == std::errc::result_out_of_range) fail(c, "is out of range" + allowed);
    if (ec != std::errc{} || ptr != end) fail(c, "is not an integer" + allowed);
    if (v < lo) fail(c, "is below " + std::to_string(lo) + allowed);
    return v;
  }

  [[noreturn]] void fail(std::size_t c, const std::string& why) const {
    throw ReplayInputError(std::string(file_), lines_.number(), std::string(header_[c]),
                           std::string(cells_[c]), why);
  }
  [[noreturn]] void fail_row(std::size_t line, const std::string& why) const {
    throw ReplayInputError(std::string(file_), line, "", "", why);
  }

  std::size_t blank_lines() const { return blank_lines_; }
  bool torn_last_row() const { return torn_last_row_; }

 private:
  Lines lines_;
  std::string_view file_;
  std::vector<std::string_view> header_;
  std::vector<std::string_view> cells_;
  std::size_t blank_lines_ = 0;
  bool torn_last_row_ = false;
};

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

ReplayInputError::ReplayInputError(std::string file, std::size_t line, std::string column,
                                   std::string value, const std::string& why)
    : std::runtime_error(compose(file, line, column, printable(value), why)),
      file_(std::move(file)),
      line_(line),
      column_(std::move(column)),
      value_(printable(value)) {}

ReplayLog parse_replay_log(std::string_view text, std::string_view file) {
  CsvReader csv(text, file);
  const std::size_t c_t = csv.col("t_s");
  const std::array<std::size_t, 4> c_w{csv.col("meas_w1_radps"), csv.col("meas_w2_radps"),
                                       csv.col("meas_w3_radps"), csv.col("meas_w4_radps")};
  const std::array<std::size_t, 3> c_phc{csv.col("true_phc_x_m"), csv.col("true_phc_y_m"),
                                         csv.col("true_phc_theta_rad")};
  const std::array<std::size_t, 3> c_body{csv.col("true_body_x_m"), csv.col("true_body_y_m"),
                                          csv.col("true_body_theta_rad")};
  ReplayLog out;
  while (csv.next()) {
    ReplayLogRow row;
    row.t_s = csv.number(c_t, false);
    if (!out.rows.empty() && !(row.t_s > out.rows.back().t_s))
      csv.fail(c_t, "is not after the previous row's " + shortest(out.rows.back().t_s) +
                        " (time must increase from tick to tick)");
    for (std::size_t i = 0; i < 4; ++i) {
      const double w = csv.number(c_w[i], true);
      if (std::isnan(w)) ++out.nan_wheel_speeds;
      row.meas_w_radps[i] = std::isnan(w) ? 0.0 : w;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      row.true_phc[i] = csv.number(c_phc[i], true);
      row.true_body[i] = csv.number(c_body[i], true);
    }
    out.rows.push_back(row);
  }
  out.blank_lines = csv.blank_lines();
  out.torn_last_row = csv.torn_last_row();
  return out;
}

ReplayDetections parse_replay_detections(std::string_view text, std::string_view file) {
  CsvReader csv(text, file);
  const std::size_t c_tick = csv.col("tick_t_s");
  const std::size_t c_t = csv.col("t_s");
  const std::size_t c_cam = csv.col("camera");
  const std::size_t c_id = csv.col("tag_id");
  const std::size_t c_ham = csv.col("hamming");
  const std::size_t c_dm = csv.col("decision_margin");
  constexpr std::array<const char*, 8> kCorners{"c0_u_px", "c0_v_px", "c1_u_px", "c1_v_px",
                                                "c2_u_px", "c2_v_px", "c3_u_px", "c3_v_px"};
  std::array<std::size_t, 8> c_corner{};
  for (std::size_t k = 0; k < 8; ++k) c_corner[k] = csv.col(kCorners[k]);
  ReplayDetections out;
  while (csv.next()) {
    ReplayDetection d;
    d.tick_t_s = csv.number(c_tick, false);
    if (!out.rows.empty() && d.tick_t_s < out.rows.back().tick_t_s)
      csv.fail(c_tick, "is before the previous row's " + shortest(out.rows.back().tick_t_s) +
                           " (rows are in tick order)");
    d.t_s = csv.number(c_t, false);
    if (d.t_s > d.tick_t_s)
      csv.fail(c_t, "is after its tick_t_s " + shortest(d.tick_t_s) +
                        " (a frame is used at or after its capture)");
    d.camera = csv.integer(c_cam, 0);
    d.tag_id = csv.integer(c_id, 0);
    d.hamming = csv.integer(c_ham, 0);
    d.decision_margin = csv.number(c_dm, false);
    for (std::size_t k = 0; k < 8; ++k) {
      d.corners_px[k] = csv.number(c_corner[k], false);
      if (std::abs(d.corners_px[k]) > ReplayDetection::kMaxPixel)
        csv.fail(c_corner[k], "is not a pixel coordinate (allowed: |value| <= 1e6 px)");
    }
    out.rows.push_back(d);
  }
  out.blank_lines = csv.blank_lines();
  out.torn_last_row = csv.torn_last_row();
  return out;
}

}  // namespace canefollow
