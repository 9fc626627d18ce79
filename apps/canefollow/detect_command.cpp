// `canefollow detect` (spec/interfaces.md, "detect --json").
#include "detect_command.hpp"

#include <fmt/format.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "canefollow/perception/detector.hpp"
#include "commands.hpp"

namespace canefollow {
namespace {

DetectorConfig detector_config(const DetectOptions& o) {
  try {
    check_tag_family(o.family);
  } catch (const std::invalid_argument&) {
    throw UsageError(fmt::format("--family: '{}' is not a known tag family; allowed: {}", o.family,
                                 fmt::join(available_tag_families(), ", ")));
  }
  // `detect` reports what the AprilTag library itself accepts (up to 2 corrected bits, any
  // decision margin), as the library's own tools do; the robot's stricter filters
  // (detector.max_hamming, detector.min_decision_margin) belong to the configuration.
  DetectorConfig c;
  c.max_hamming = 2;
  c.min_decision_margin = 0.0;
  if (!(o.decimate >= 1.0 && o.decimate <= 8.0)) {
    throw UsageError(fmt::format("--decimate: {} is out of range; allowed: [1, 8]", o.decimate));
  }
  c.decimate = o.decimate;
  if (o.refine_edges == "on") {
    c.refine_edges = true;
  } else if (o.refine_edges == "off") {
    c.refine_edges = false;
  } else {
    throw UsageError(
        fmt::format("--refine-edges: '{}' is not allowed; allowed: on, off", o.refine_edges));
  }
  return c;
}

}  // namespace

int run_detect(const DetectOptions& options, std::FILE* out, std::FILE* err) {
  if (options.images.empty()) throw UsageError("IMAGE: no image given; allowed: one or more files");
  const DetectorConfig config = detector_config(options);
  Detector detector(options.family, config);
  // An unreadable image gets our one line on stderr, not OpenCV's own warning as well.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  int status = 0;
  bool first = true;
  if (options.json) {
    fmt::print(out, "[");
  } else {
    fmt::print(out, "{:<32} {:>5} {:>4} {:>8} {:>19}  {}\n", "file", "id", "ham", "margin",
               "center_px", "corners_px (library order)");
  }
  for (const std::string& file : options.images) {
    const cv::Mat gray = cv::imread(file, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) {
      fmt::print(err, "canefollow detect: cannot read image '{}'\n", file);
      status = 2;
      continue;
    }
    if (!detector_accepts_size(gray.cols, gray.rows, config.decimate)) {
      const int min_px = min_image_px(config.decimate);
      fmt::print(err,
                 "canefollow detect: image '{}' is {}x{} px: too small for --decimate {} "
                 "(allowed: at least {}x{} px, {} px each way after decimation)\n",
                 file, gray.cols, gray.rows, config.decimate, min_px, min_px, kMinDecimatedImagePx);
      status = 2;
      continue;
    }
    for (const TagDetection& d : detector.detect(gray, 0)) {
      const auto& p = d.corners_px;
      if (options.json) {
        // One detection a line (spec/interfaces.md, "detect --json").
        const nlohmann::ordered_json j{{"file", file},
                                       {"id", d.tag_id},
                                       {"family", options.family},
                                       {"hamming", d.hamming},
                                       {"decision_margin", d.decision_margin},
                                       {"center", {d.center_px.x(), d.center_px.y()}},
                                       {"corners",
                                        {{p[0].x(), p[0].y()},
                                         {p[1].x(), p[1].y()},
                                         {p[2].x(), p[2].y()},
                                         {p[3].x(), p[3].y()}}}};
        fmt::print(out, "{}\n  {}", first ? "" : ",",
                   j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace));
      } else {
        fmt::print(out,
                   "{:<32} {:>5} {:>4} {:>8.2f} ({:>8.3f} {:>8.3f})  ({:.3f} {:.3f}) ({:.3f} "
                   "{:.3f}) ({:.3f} {:.3f}) ({:.3f} {:.3f})\n",
                   file, d.tag_id, d.hamming, d.decision_margin, d.center_px.x(), d.center_px.y(),
                   p[0].x(), p[0].y(), p[1].x(), p[1].y(), p[2].x(), p[2].y(), p[3].x(), p[3].y());
      }
      first = false;
    }
  }
  if (options.json) fmt::print(out, "{}]\n", first ? "" : "\n");
  return status;
}

void add_detect_command(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<DetectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "detect",
      "Run the AprilTag detector on image files and print each detection (pixel centres at "
      "integer coordinates, OpenCV's convention)");
  cmd->add_option("IMAGE", options->images, "Image files (read as 8-bit grayscale)")->required();
  cmd->add_option("--family", options->family, "Tag family")->capture_default_str();
  cmd->add_option("--decimate", options->decimate, "quad_decimate, in [1, 8]")
      ->capture_default_str();
  cmd->add_option("--refine-edges", options->refine_edges, "Edge refinement: on or off")
      ->capture_default_str();
  cmd->add_flag("--json", options->json, "Print a JSON array instead of a table");
  cmd->callback([options, &exit_code] { exit_code = run_detect(*options, stdout, stderr); });
}

}  // namespace canefollow
