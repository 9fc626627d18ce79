// `canefollow run --config FILE`: the real robot. V4L2 cameras (through OpenCV's videoio),
// the serial microcontroller, the steady clock, and the same following loop as the
// simulator. Logs to an output folder like a simulated trial (without ground truth).
#include <fmt/format.h>

#include <csignal>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "canefollow/backends/serial_base.hpp"
#include "canefollow/config/config_yaml.hpp"
#include "canefollow/runtime/following_loop.hpp"
#include "commands.hpp"
#include "link_guard.hpp"
#include "mcap_recorder.hpp"
#include "trial_output.hpp"

namespace canefollow {

namespace {

// The operator's e-stop and its reset, from signals (README "The program"): SIGUSR1 presses
// the e-stop (held until the supervisor has latched it, then released: the robot stays in
// estop, wheels cut, awaiting the reset); SIGUSR2 is the reset.
volatile std::sig_atomic_t g_operator_estop = 0;
volatile std::sig_atomic_t g_operator_reset = 0;

void on_estop_signal(int) {
  g_operator_estop = 1;
}
void on_reset_signal(int) {
  g_operator_reset = 1;
}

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
      : target_(cfg.target_body()), writer_(writer), quiet_(quiet) {
    for (const CameraConfig& c : cfg.cameras) camera_names_.push_back(c.name);
  }
  void on_tick(const TickRecord& rec) override {
    const TickCommand& cmd = *rec.command;
    if (cmd.state == SafetyState::kEstop) g_operator_estop = 0;  // latched: release the press
    loop_ = rec.loop;
    const LogRow row = loop_log_row(rec, target_);
    writer_.write_log(row);
    if (mcap_ != nullptr) mcap_->record(rec, row);
    write_detections(writer_, rec);
    if (cmd.has_event && !quiet_)
      fmt::print(stderr, "t = {:.2f} s: {} -> {} ({})\n", cmd.event.t_s, to_string(cmd.event.from),
                 to_string(cmd.event.to), cmd.event.cause);
    // Camera health events (a camera without frames, or without tags with a leg in view).
    for (const CameraHealthEvent& e : rec.health_events) {
      const auto i = static_cast<std::size_t>(e.camera);
      if (!quiet_)
        fmt::print(stderr, "t = {:.2f} s: health: {}\n", e.t_s,
                   describe(e, i < camera_names_.size() ? camera_names_[i] : "?"));
    }
    if (rec.t_s >= next_flush_s_) {
      writer_.flush();
      next_flush_s_ = rec.t_s + 1.0;
    }
  }

  const LoopStats& loop() const { return loop_; }
  void set_mcap(McapRecorder* mcap) { mcap_ = mcap; }  // run.mcap beside log.csv, or none

 private:
  LoopStats loop_;
  Pose2 target_;
  TrialWriter& writer_;
  McapRecorder* mcap_ = nullptr;
  bool quiet_;
  std::vector<std::string> camera_names_;
  double next_flush_s_ = 1.0;
};

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  struct Options {
    std::string config_path, method, out;
    std::vector<std::string> devices;
    double duration_s = 0.0;
    bool quiet = false;
    bool no_mcap = false;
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
  cmd->add_flag("--no-mcap", o->no_mcap, "Do not write run.mcap (docs/mcap.md)");
  cmd->callback([o, &exit_code]() {
    const Config cfg = load_config_with_method(o->config_path, o->method);
    const std::filesystem::path dir =
        o->out.empty() ? new_run_dir("runs", "robot") : std::filesystem::path(o->out);
    // The microcontroller's port first: one that cannot be opened is bad input (exit 2).
    SerialBase base(cfg);
    if (!base.connected())
      throw UsageError(serial_open_error("base.serial.port '" + cfg.base.serial.port + "'", base));
    SteadyClock clock;
    V4l2Cameras cameras(cfg, o->devices, clock);
    FollowingLoop loop(cfg);
    TrialWriter writer(dir);
    writer.write_text("config.yaml", config_to_yaml(cfg));
    RunObserver observer(cfg, writer, o->quiet);
    std::unique_ptr<McapRecorder> mcap;  // closed by its destructor if the run throws
    if (!o->no_mcap) {
      mcap = std::make_unique<McapRecorder>(dir / "run.mcap", cfg, /*simulated=*/false);
      observer.set_mcap(mcap.get());
    }
    RunLimits limits;
    limits.duration_s = o->duration_s;
    limits.stop_flag = &g_stop_requested;
    limits.estop_flag = &g_operator_estop;
    limits.reset_flag = &g_operator_reset;
    std::signal(SIGUSR1, on_estop_signal);
    std::signal(SIGUSR2, on_reset_signal);
    EndWhenLinkGivenUp guarded(cameras, base);
    run_following(clock, guarded, base, loop, observer, limits);
    writer.close();
    if (mcap) mcap->close();
    // A loop that could not keep real time says so, even with --quiet.
    const LoopStats& ls = observer.loop();
    if (!o->quiet || ls.overruns > 0 || ls.stalls > 0) {
      fmt::print(stderr, "loop: {} ticks, {} overruns, {} stalls, max {:.1f} ms late\n", ls.ticks,
                 ls.overruns, ls.stalls, 1e3 * ls.max_late_s);
    }
    if (base.gave_up()) throw std::runtime_error(base.loss_report());  // exit 1
    exit_code = g_stop_requested != 0 ? 130 : 0;
  });
}

}  // namespace canefollow
