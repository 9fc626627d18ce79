// `canefollow run --config FILE`: the real robot. V4L2 cameras (through OpenCV's videoio),
// the serial microcontroller, the steady clock, and the same following loop as the
// simulator. Logs to an output folder like a simulated trial (without ground truth).
#include <fmt/format.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "canefollow/backends/serial_base.hpp"
#include "canefollow/config/config_yaml.hpp"
#include "canefollow/runtime/following_loop.hpp"
#include "commands.hpp"
#include "trial_output.hpp"

namespace canefollow {

namespace {

/// The robot's cameras: /dev/videoN for camera N (in the config's order, or the device given
/// with --camera-device), opened at the configured size and rate, grabbed together each tick.
class V4l2Cameras final : public CameraSource {
 public:
  V4l2Cameras(const Config& cfg, const std::vector<std::string>& devices, const Clock& clock)
      : clock_(clock) {
    for (std::size_t i = 0; i < cfg.cameras.size(); ++i) {
      const std::string dev = i < devices.size() ? devices[i] : fmt::format("/dev/video{}", i);
      auto cap = std::make_unique<cv::VideoCapture>(dev, cv::CAP_V4L2);
      if (!cap->isOpened())
        throw std::runtime_error(
            fmt::format("camera {} ({}): cannot open {}", i, cfg.cameras[i].name, dev));
      cap->set(cv::CAP_PROP_FRAME_WIDTH, cfg.cameras[i].width);
      cap->set(cv::CAP_PROP_FRAME_HEIGHT, cfg.cameras[i].height);
      cap->set(cv::CAP_PROP_FPS, cfg.rate_hz);
      cap->set(cv::CAP_PROP_BUFFERSIZE, 1);
      caps_.push_back(std::move(cap));
    }
  }
  bool read(double /*t_s*/, std::vector<CameraFrame>& frames) override {
    frames.clear();
    std::vector<bool> grabbed(caps_.size());
    const double t_grab_s = clock_.now_s();
    for (std::size_t i = 0; i < caps_.size(); ++i) grabbed[i] = caps_[i]->grab();
    for (std::size_t i = 0; i < caps_.size(); ++i) {
      if (!grabbed[i] || !caps_[i]->retrieve(bgr_)) continue;
      CameraFrame f;
      f.camera = static_cast<int>(i);
      f.t_capture_s = t_grab_s;
      f.has_image = true;
      if (bgr_.channels() == 1) {
        f.image = bgr_.clone();
      } else {
        cv::cvtColor(bgr_, f.image, cv::COLOR_BGR2GRAY);
      }
      frames.push_back(std::move(f));
    }
    return true;
  }

 private:
  const Clock& clock_;
  std::vector<std::unique_ptr<cv::VideoCapture>> caps_;
  cv::Mat bgr_;
};

class RunObserver final : public TickObserver {
 public:
  RunObserver(const Config& cfg, TrialWriter& writer, bool quiet)
      : target_(cfg.target_body()), writer_(writer), quiet_(quiet) {}
  void on_tick(const TickRecord& rec) override {
    const TickCommand& cmd = *rec.command;
    const LogRow row = loop_log_row(rec, target_);
    writer_.write_log(row);
    write_detections(writer_, rec);
    if (cmd.has_event && !quiet_)
      fmt::print(stderr, "t = {:.2f} s: {} -> {} ({})\n", cmd.event.t_s, to_string(cmd.event.from),
                 to_string(cmd.event.to), cmd.event.cause);
    if (rec.t_s >= next_flush_s_) {
      writer_.flush();
      next_flush_s_ = rec.t_s + 1.0;
    }
  }

 private:
  Pose2 target_;
  TrialWriter& writer_;
  bool quiet_;
  double next_flush_s_ = 1.0;
};

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  struct Options {
    std::string config_path, method, out;
    std::vector<std::string> devices;
    double duration_s = 0.0;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "run", "The real robot: V4L2 cameras, the serial microcontroller, the same loop");
  cmd->add_option("--config", o->config_path, "Robot configuration (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--method", o->method, "Overrides the config's method")
      ->check(CLI::IsMember({"paper", "improved"}));
  cmd->add_option("--camera-device", o->devices,
                  "Video devices in the config's camera order (default /dev/video0..3)");
  cmd->add_option("--duration", o->duration_s, "Stop after this long (s)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", o->out, "Output folder (default: a new folder under runs/)");
  cmd->add_flag("--quiet", o->quiet, "No event messages");
  cmd->callback([o, &exit_code]() {
    const Config cfg = load_config_with_method(o->config_path, o->method);
    const std::filesystem::path dir =
        o->out.empty() ? new_run_dir("runs", "robot") : std::filesystem::path(o->out);
    SteadyClock clock;
    V4l2Cameras cameras(cfg, o->devices, clock);
    SerialBase base(cfg);
    FollowingLoop loop(cfg);
    TrialWriter writer(dir);
    writer.write_text("config.yaml", config_to_yaml(cfg));
    RunObserver observer(cfg, writer, o->quiet);
    RunLimits limits;
    limits.duration_s = o->duration_s;
    limits.stop_flag = &g_stop_requested;
    run_following(clock, cameras, base, loop, observer, limits);
    writer.close();
    exit_code = g_stop_requested != 0 ? 130 : 0;
  });
}

}  // namespace canefollow
