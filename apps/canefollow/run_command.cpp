// `canefollow run --config FILE`: the real robot. V4L2 cameras (backends/capture: a capture
// thread per camera, or a recording played back with --frames), the serial microcontroller,
// the steady clock, and the same following loop as the simulator. Logs to an output folder
// like a simulated trial (without ground truth).
#include <fmt/format.h>

#include <csignal>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "camera_info_output.hpp"
#include "canefollow/backends/serial_base.hpp"
#include "canefollow/capture/capture_source.hpp"
#include "canefollow/capture/frame_recorder.hpp"
#include "canefollow/capture/recording_player.hpp"
#include "canefollow/capture/v4l2_capture.hpp"
#include "canefollow/config/config_yaml.hpp"
#include "canefollow/runtime/following_loop.hpp"
#include "commands.hpp"
#include "end_at_rest.hpp"
#include "link_guard.hpp"
#include "mcap_recorder.hpp"
#include "run_summary.hpp"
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

/// Camera i's device: --camera-device's i-th, else cameras[i].device, else /dev/video<i>.
std::string camera_device(const Config& cfg, const std::vector<std::string>& devices,
                          std::size_t i) {
  if (i < devices.size()) return devices[i];
  if (!cfg.cameras[i].device.empty()) return cfg.cameras[i].device;
  return fmt::format("/dev/video{}", i);
}

/// Plays the recording `frames_path` into `cameras` (--frames), its first frame arriving at
/// `start_s` on the loop's clock. A recording that cannot be played is bad input.
void start_playback(capture::CaptureSource& cameras, const Config& cfg,
                    const std::string& frames_path, capture::PlaybackClock& play_clock,
                    double start_s) {
  std::vector<cv::Size> sizes;
  for (const CameraConfig& c : cfg.cameras) sizes.emplace_back(c.width, c.height);
  try {
    capture::start_recording_playback(cameras, frames_path, start_s, sizes, play_clock);
  } catch (const capture::RecordingError& e) {
    throw UsageError(fmt::format("--frames: {}", e.what()));
  }
}

/// The robot's cameras behind the seam (backends/capture, docs/capture.md): a capture thread
/// per V4L2 device, MJPEG at the configured size and rate, camera_exposure_s, camera_gain.
/// `clock_offset_s`: the loop clock's time minus CLOCK_MONOTONIC's. A device that cannot be
/// opened or cannot give MJPEG at the size is bad input.
void start_devices(capture::CaptureSource& cameras, const Config& cfg,
                   const std::vector<std::string>& devices, double clock_offset_s, bool quiet) {
  for (std::size_t i = 0; i < cfg.cameras.size(); ++i) {
    capture::V4l2Settings s;
    s.device = camera_device(cfg, devices, i);
    s.width = cfg.cameras[i].width;
    s.height = cfg.cameras[i].height;
    s.rate_hz = cfg.rate_hz;
    s.exposure_s = cfg.camera_exposure_s;
    s.gain = cfg.camera_gain;
    std::shared_ptr<capture::V4l2Device> dev;
    try {
      dev = std::make_shared<capture::V4l2Device>(s);
    } catch (const std::runtime_error& e) {
      throw UsageError(fmt::format("camera {} ({}): {}", i, cfg.cameras[i].name, e.what()));
    }
    for (const std::string& w : dev->warnings())
      if (!quiet) fmt::print(stderr, "camera {} ({}): {}\n", i, cfg.cameras[i].name, w);
    capture::start_v4l2_capture(cameras, static_cast<int>(i), std::move(dev), clock_offset_s,
                                cv::Size(s.width, s.height));
  }
}

/// Each camera's capture accounting, one line each (also with --quiet when frames were lost).
void report_capture(const capture::CaptureSource& cameras, const Config& cfg, bool quiet) {
  for (int i = 0; i < cameras.cameras(); ++i) {
    const capture::CameraCaptureStats s = cameras.stats(i);
    const bool lost = s.frames.drops > 0 || s.frames.gaps > 0 || s.decode_failures > 0 ||
                      s.repeated > 0 || !s.end_reason.empty();
    if (quiet && !lost) continue;
    fmt::print(stderr,
               "camera {} ({}): {} frames at {:.1f} Hz, jitter {:.2f} ms, {} dropped, {} gaps, "
               "{} undecodable, {} repeated, {} not taken by the loop{}\n",
               i, cfg.cameras[static_cast<std::size_t>(i)].name, s.frames.frames,
               s.frames.rate_hz(), 1e3 * s.frames.jitter_rms_s, s.frames.drops, s.frames.gaps,
               s.decode_failures, s.repeated, s.mailbox.overwritten,
               s.end_reason.empty() ? "" : "; ended: " + s.end_reason);
  }
}

/// capture.json: the same accounting for the output folder.
std::string capture_json(const capture::CaptureSource& cameras) {
  std::string out = "{\"cameras\": [";
  for (int i = 0; i < cameras.cameras(); ++i) {
    const capture::CameraCaptureStats s = cameras.stats(i);
    out += fmt::format(
        "{}{{\"camera\": {}, \"frames\": {}, \"rate_hz\": {:.3f}, \"jitter_rms_ms\": {:.4f}, "
        "\"max_interval_ms\": {:.3f}, \"drops\": {}, \"gaps\": {}, \"undecodable\": {}, "
        "\"repeated\": {}, \"host_timestamps\": {}, \"taken\": {}, \"overwritten\": {}, "
        "\"ended\": {}, \"end_reason\": {}}}",
        i == 0 ? "" : ", ", i, s.frames.frames, s.frames.rate_hz(), 1e3 * s.frames.jitter_rms_s,
        1e3 * s.frames.max_interval_s, s.frames.drops, s.frames.gaps, s.decode_failures, s.repeated,
        s.host_timestamps, s.mailbox.taken, s.mailbox.overwritten, s.ended ? "true" : "false",
        nlohmann::json(s.end_reason).dump());
  }
  return out + "]}\n";
}

class RunObserver final : public TickObserver {
 public:
  RunObserver(const Config& cfg, TrialWriter& writer, bool quiet)
      : target_(cfg.target_body()),
        writer_(writer),
        quiet_(quiet),
        summary_(static_cast<std::size_t>(600.0 * cfg.rate_hz)) {
    for (const CameraConfig& c : cfg.cameras) camera_names_.push_back(c.name);
  }
  void on_tick(const TickRecord& rec) override {
    const TickCommand& cmd = *rec.command;
    if (cmd.state == SafetyState::kEstop) g_operator_estop = 0;  // latched: release the press
    loop_ = rec.loop;
    summary_.add(rec, writer_);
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
  const RunSummaryCollector& summary() const { return summary_; }
  void set_mcap(McapRecorder* mcap) { mcap_ = mcap; }  // run.mcap beside log.csv, or none

 private:
  LoopStats loop_;
  Pose2 target_;
  TrialWriter& writer_;
  McapRecorder* mcap_ = nullptr;
  bool quiet_;
  std::vector<std::string> camera_names_;
  double next_flush_s_ = 1.0;
  RunSummaryCollector summary_;
};

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  struct Options {
    std::string config_path, method, out;
    std::vector<std::string> devices;
    std::string frames, record_frames;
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
                  "Video devices in the config's camera order (default: cameras[].device)");
  cmd->add_option("--frames", o->frames,
                  "Play this recording of frames (docs/capture.md) instead of the cameras; the "
                  "run ends when it is played out and the robot is at rest")
      ->check(CLI::ExistingFile);
  cmd->add_option("--record-frames", o->record_frames,
                  "Record every camera frame (MJPEG as captured) to this file (docs/capture.md)");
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
    const double clock_offset_s = clock.now_s() - capture::monotonic_now_s();
    capture::MonotonicPlaybackClock play_clock(clock_offset_s);
    // Declared before the cameras: their threads (stopped first) use it.
    std::unique_ptr<capture::FrameRecorder> recorder;
    capture::CaptureSource cameras(static_cast<int>(cfg.cameras.size()), cfg.dt_s(),
                                   /*end_when_drained=*/!o->frames.empty());
    if (!o->record_frames.empty()) {
      try {
        recorder = std::make_unique<capture::FrameRecorder>(o->record_frames);
      } catch (const std::runtime_error& e) {
        throw UsageError(fmt::format("--record-frames: {}", e.what()));
      }
      cameras.set_recorder(recorder.get());
    }
    if (o->frames.empty()) {
      start_devices(cameras, cfg, o->devices, clock_offset_s, o->quiet);
    } else {
      try {
        (void)capture::scan_recording(o->frames);  // refused before anything is written
      } catch (const capture::RecordingError& e) {
        throw UsageError(fmt::format("--frames: {}", e.what()));
      }
    }
    FollowingLoop loop(cfg);
    TrialWriter writer(dir);
    writer.write_text("config.yaml", config_to_yaml(cfg));
    write_camera_infos(writer, cfg);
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
    // Every camera ended (unplugged, or the recording played out): a controlled stop first.
    EndAtRestWhenCamerasEnd at_rest(cameras, observer, stop_bound_s(cfg), o->quiet);
    EndWhenLinkGivenUp guarded(at_rest, base);
    if (!o->frames.empty()) start_playback(cameras, cfg, o->frames, play_clock, clock.now_s());
    const double wall0_s = wall_now_s();
    run_following(clock, guarded, base, loop, at_rest, limits);
    const double wall_s = wall_now_s() - wall0_s;
    cameras.stop();
    writer.close();
    RunSummary summary;
    summary.method = cfg.method == Method::kPaper ? "paper" : "improved";
    summary.wall_s = wall_s;
    summary.detector_tracking = loop.frame_detector().tracking();
    summary.full_searches = loop.frame_detector().full_searches();
    summary.skipped_frames = loop.frame_detector().skipped_frames();
    summary.capture_json = capture_json(cameras);
    observer.summary().fill(summary);
    writer.write_text("capture.json", summary.capture_json);
    writer.write_text("summary.json", run_summary_json(summary));
    if (mcap) mcap->close();
    report_capture(cameras, cfg, o->quiet);
    if (recorder) recorder->close();  // throws (exit 1) naming the file when it failed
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
