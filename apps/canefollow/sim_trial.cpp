// One simulated trial, end to end (sim_trial.hpp): checks the options, loads the scenario,
// builds the world from the truth and the robot's belief from the configuration, wires the
// world's clock, cameras and base to the one following loop and writes the output folder.
// The parts live beside it: sim_adapters (clocks and cameras), trial_scoring (the following
// trial's observer), bench_velocity (Test 1), summary_json and summary_table (the summary).
#include "sim_trial.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <memory>

#include "bench_velocity.hpp"
#include "camera_info_output.hpp"
#include "canefollow/backends/serial_base.hpp"
#include "canefollow/capture/recording_cameras.hpp"
#include "canefollow/config/config_yaml.hpp"
#include "canefollow/runtime/following_loop.hpp"
#include "canefollow/sim/image_cameras.hpp"
#include "canefollow/sim/scenario_family.hpp"
#include "canefollow/sim/sim_base.hpp"
#include "canefollow/sim/world.hpp"
#include "canefollow/sim/world_deviation.hpp"
#include "commands.hpp"
#include "link_guard.hpp"
#include "mcap_recorder.hpp"
#include "sim_adapters.hpp"
#include "summary_json.hpp"
#include "trial_output.hpp"
#include "trial_scoring.hpp"

namespace canefollow {

namespace {

using Clock_ = std::chrono::steady_clock;

sim::Ground parse_ground_option(const std::string& g) {
  if (g == "asphalt") return sim::Ground::kAsphalt;
  if (g == "brick") return sim::Ground::kBrick;
  throw UsageError(fmt::format("--ground: '{}' is not a ground; allowed: asphalt, brick", g));
}

}  // namespace

TrialResult run_trial(const Config& cfg_given, const TrialOptions& opts) {
  if (opts.sensing != "geometric" && opts.sensing != "image")
    throw UsageError(fmt::format("--sensing: '{}' is not a sensing mode; allowed: geometric, image",
                                 opts.sensing));
  const bool serial = opts.base.rfind("serial:", 0) == 0;
  if (opts.base != "sim" && !(serial && opts.base.size() > 7))
    throw UsageError(
        fmt::format("--base: '{}' is not a base; allowed: sim, serial:PATH", opts.base));
  if (!(opts.duration_s >= 0.0 && opts.duration_s <= kMaxDurationS))
    throw UsageError(fmt::format("--duration: {} is not allowed; allowed: (0, {}] s",
                                 opts.duration_s, kMaxDurationS));
  const sim::Ground ground = parse_ground_option(opts.ground);
  sim::Subject subject;
  try {
    subject = sim::subject_by_name(opts.subject);
  } catch (const std::exception&) {
    throw UsageError(fmt::format("--subject: '{}' is not a subject; allowed: {}", opts.subject,
                                 fmt::join(sim::subject_names(), ", ")));
  }
  sim::Scenario scenario = sim::load_scenario(opts.scenario, scenarios_dir().string());
  const bool bench = scenario.kind == sim::ScenarioKind::kBenchVelocity;
  if (serial && bench)
    throw UsageError("--base: bench-velocity runs on the simulated base only (sim)");
  // The bench measures the base; rendering frames for it (16 s per simulated second) would
  // change nothing it measures.
  if (opts.sensing == "image" && bench)
    throw UsageError(
        "--sensing: bench-velocity runs with geometric sensing only (it measures "
        "the base, not the cameras)");
  if (serial) {
    // The base and host faults are injected by the simulated base and clock.
    for (const sim::Event& e : scenario.events) {
      using sim::EventType;
      const char* name = e.type == EventType::kLinkStall     ? "link_stall"
                         : e.type == EventType::kLinkCorrupt ? "link_corrupt"
                         : e.type == EventType::kMcuReset    ? "mcu_reset"
                         : e.type == EventType::kMotorFault  ? "motor_fault"
                         : e.type == EventType::kLoopStall   ? "loop_stall"
                         : e.type == EventType::kClockJump   ? "clock_jump"
                                                             : nullptr;
      if (name != nullptr)
        throw UsageError(fmt::format(
            "--base: '{}' cannot inject the scenario's {} event (allowed with --base sim)",
            opts.base, name));
    }
  }
  if (opts.speed_mps > 0.0) {
    scenario.speed.mode = sim::SpeedProfile::Mode::kConstant;
    scenario.speed.constant_mps = opts.speed_mps;
  }
  // A scenario family (docs/transients.md) may put the robot on the user's other side or
  // give it other cameras: it fits itself to the config and the walker (their speed) before
  // anything reads them.
  Config cfg_fitted = cfg_given;
  sim::fit_family_to_trial(scenario, cfg_fitted, subject);
  const Config& cfg_in = cfg_fitted;

  // The world against the robot's belief: `--world ideal` turns every effect off, else the
  // scenario's `world:` section says which are on. With calibration errors the world is drawn
  // from the belief and the trial's seed (world_deviation.hpp), the same for either method.
  if (opts.world == "ideal") {
    scenario.world = sim::WorldRealism::ideal();
  } else if (opts.world != "realistic") {
    throw UsageError(
        fmt::format("--world: '{}' is not a world; allowed: realistic, ideal", opts.world));
  }
  const sim::WorldDeviation deviation =
      scenario.world.calibration_errors ? sim::draw_world_deviation(cfg_in, opts.seed, subject.name)
                                        : sim::ideal_world_deviation(cfg_in);
  Config cfg = cfg_in;
  // The errors are scored against the configured target; the control target may be moved by a
  // constant (the calibrated paper baseline, docs/metrics.md).
  const Pose2 scored_target = cfg.target_body();
  cfg.control.target.x_m += opts.target_offset.x_m;
  cfg.control.target.y_m += opts.target_offset.y_m;
  cfg.control.target.theta_deg += opts.target_offset.theta_deg;
  // The robot is told the user's calf radius and ankle distance as measured with a tape: the
  // truth plus the tape's error (zero in the ideal world).
  if (opts.calf_radius_from_subject)
    cfg.person.calf_radius_m = subject.calf_radius_m + deviation.calf_radius_tape_m;
  if (opts.ankle_from_subject) {
    // The tags sit at the scenario's tag height (by default the cameras' true mean height).
    cfg.person.ankle_below_tag_m =
        std::max(0.01, sim::tag_height_m(deviation.world_config(cfg_in), scenario) -
                           subject.ankle_height_m + deviation.ankle_below_tag_tape_m);
  }
  // Test 2 carries one tag (worn as t0 of the left calf) on a fixture: the person is that leg.
  if (scenario.kind == sim::ScenarioKind::kBenchTag) cfg.fusion.single_leg = true;
  validate(cfg);
  sim::check_scenario_with_config(scenario, cfg);

  // The world (its cameras, tags and base) is built from the truth; the robot (the loop,
  // config.yaml) keeps the belief.
  // The control target is the robot's choice, not the world's: the world (the robot's start
  // beside the user, the hand's rest on the handle) is laid out from the configured target,
  // so the calibrated baseline's shifted target runs in the same world as the other methods.
  Config world_src = cfg;
  world_src.control.target = cfg_in.control.target;
  const Config world_cfg = deviation.world_config(world_src);
  sim::SimParameters world_params;
  if (deviation.applied) world_params.X_leg_placed = deviation.X_leg_placed();
  sim::SimWorld world(world_cfg, scenario, subject, ground, opts.seed, world_params);
  // The trial's length sizes its work: a 100 km path at a slow walk would run for days.
  if (opts.duration_s <= 0.0 && world.duration_s() > kMaxDurationS) {
    throw sim::ScenarioError(fmt::format(
        "scenario {}: lasts about {:.0f} s (path, speed and events); allowed: at most {:.0f} s "
        "(24 h): shorten it or cut it with --duration",
        scenario.source_file, world.duration_s(), kMaxDurationS));
  }
  FollowingLoop loop(cfg);

  TrialResult r;
  r.scenario = scenario.name;
  r.subject = subject.name;
  r.ground = opts.ground;
  r.method = cfg.method == Method::kPaper ? "paper" : "improved";
  if (!opts.method_label.empty()) r.method = opts.method_label;
  r.sensing = opts.sensing;
  r.seed = opts.seed;
  r.out_dir = opts.out_dir;
  r.world_json = world_summary_json(opts.world, scenario.world, deviation);

  // The serial base opens its port before anything is written: a port that cannot be opened
  // at the start is bad input (exit 2), not a trial on a dead link.
  std::unique_ptr<SerialBase> serial_base;
  if (serial) {
    Config scfg = cfg;
    scfg.base.serial.port = opts.base.substr(7);
    serial_base = std::make_unique<SerialBase>(scfg);
    if (!serial_base->connected())
      throw UsageError(serial_open_error("--base " + opts.base, *serial_base));
  }

  std::unique_ptr<TrialWriter> writer;
  if (!opts.out_dir.empty()) {
    writer = std::make_unique<TrialWriter>(opts.out_dir);
    writer->write_text("config.yaml", config_to_yaml(cfg));
    write_camera_infos(*writer, cfg);
  }
  // A following trial is scored against the truth; the velocity bench scores the base.
  const double expected_s = opts.duration_s > 0.0 ? opts.duration_s : world.duration_s();
  std::unique_ptr<TrialObserver> scoring;
  std::unique_ptr<VelocityBench> velocity_bench;
  if (bench) {
    velocity_bench = std::make_unique<VelocityBench>(cfg, world, writer.get());
  } else {
    scoring = std::make_unique<TrialObserver>(cfg, world, writer.get(), opts.quiet, expected_s,
                                              scored_target);
  }
  TickObserver& observer = bench ? static_cast<TickObserver&>(*velocity_bench) : *scoring;
  std::unique_ptr<McapRecorder> mcap;  // closed by its destructor if the trial throws
  if (writer && opts.mcap) {
    mcap = std::make_unique<McapRecorder>(opts.out_dir / "run.mcap", cfg, /*simulated=*/true);
    if (bench) {
      velocity_bench->set_mcap(mcap.get());
    } else {
      scoring->set_mcap(mcap.get());
    }
  }

  std::unique_ptr<sim::ImageCameras> images;
  if (opts.sensing == "image")
    images = std::make_unique<sim::ImageCameras>(world_cfg, world, opts.seed);
  // The bench ends with its profile (its last tick at the profile's end), or at --duration.
  const double bench_s = opts.duration_s > 0.0
                             ? std::min(opts.duration_s, scenario.bench_duration_s())
                             : scenario.bench_duration_s();
  TrialCameras trial_cameras(world, images.get(), bench ? bench_s : opts.duration_s);
  std::unique_ptr<capture::RecordingCameras> recording;  // --record-frames (docs/capture.md)
  if (!opts.record_frames.empty()) {
    try {
      recording = std::make_unique<capture::RecordingCameras>(trial_cameras, opts.record_frames);
    } catch (const std::runtime_error& e) {
      throw UsageError(fmt::format("--record-frames: {}", e.what()));
    }
  }
  OperatorEvents cameras(recording ? static_cast<CameraSource&>(*recording) : trial_cameras, world);

  RunLimits limits;
  limits.stop_flag = &g_stop_requested;
  limits.estop_flag = &cameras.estop;
  limits.reset_flag = &cameras.reset;
  // Test 3 (bench-detect): the robot stands in front of the treadmill; the loop runs but its
  // commands are not sent (the wheels are held braked).
  limits.hold_still = scenario.kind == sim::ScenarioKind::kTreadmill;
  r.follows = !limits.hold_still;
  if (bench) {
    limits.command_source = velocity_bench.get();
    r.follows = false;
  }
  const auto wall0 = Clock_::now();
  std::string link_lost;  // the link gone for good: the run ended early (exit 1)
  if (serial) {
    SerialPacedClock clock(world, *serial_base);
    EndWhenLinkGivenUp guarded(cameras, *serial_base);
    run_following(clock, guarded, *serial_base, loop, observer, limits);
    link_lost = serial_base->loss_report();
  } else {
    sim::SimBase base(cfg, world, opts.seed);
    SimClock clock(base, world.scenario());
    EndWhenLinkGivenUp guarded(cameras, base);
    run_following(clock, guarded, base, loop, observer, limits);
    link_lost = base.loss_report();
  }
  r.wall_s = std::chrono::duration<double>(Clock_::now() - wall0).count();
  if (bench) {
    velocity_bench->fill(r);
    r.duration_s = velocity_bench->last_t_s();
  } else {
    scoring->fill(r);
    r.duration_s = scoring->last_t_s();
  }
  r.realtime_factor = r.wall_s > 0.0 ? r.duration_s / r.wall_s : 0.0;
  r.detector_tracking = loop.frame_detector().tracking();
  r.full_searches = loop.frame_detector().full_searches();
  r.skipped_frames = loop.frame_detector().skipped_frames();
  r.interrupted = g_stop_requested != 0;
  if (!opts.quiet && !bench) fmt::print(stderr, "\n");  // after the progress line
  if (writer) {
    writer->close();
    writer->write_text("summary.json", summary_json(r));
  }
  if (mcap) mcap->close();  // after summary.json: a failed run.mcap (exit 1) keeps the rest
  if (recording) recording->close();
  if (!link_lost.empty()) throw std::runtime_error(link_lost);
  return r;
}

void TrialResult::set_link_and_loop(const BaseStatus& status, const LoopStats& loop_stats) {
  commands_sent = status.commands_sent;
  host_rx_errors = status.host_rx_errors;
  host_lost_frames = status.host_lost_frames;
  mcu_rx_errors = status.rx_errors;
  loop = loop_stats;
}

}  // namespace canefollow
