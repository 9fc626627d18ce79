// libFuzzer harness: the scenario loader (backends/sim, docs/scenarios.md) on arbitrary file
// text, and what the simulator first does with an accepted scenario. Beyond "no crash, no UB,
// no hang", it checks:
// - bad input is refused with ScenarioError only (the CLI's exit 2): any other exception
//   escaping the loader ends the run as a crash;
// - an accepted walk has a path the simulator can build (Path() does not throw), finite at
//   every arc length; the speed profile and the bench profile are finite at every time;
// - the simulated world built from it (default configuration, subject P1) has a finite,
//   bounded duration (a trial that sizes its work by it must end), and its first steps give
//   a finite ground truth. The world may refuse a scenario that does not fit its subject
//   (std::invalid_argument, e.g. a Table I trial the subject did not walk).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "canefollow/config/config.hpp"
#include "canefollow/sim/path.hpp"
#include "canefollow/sim/scenario.hpp"
#include "canefollow/sim/subject.hpp"
#include "canefollow/sim/world.hpp"

namespace {

namespace sim = canefollow::sim;

// Longest trial the simulator may be asked to run, s: 100 days, far above what the loader
// allows (24 h of events, 100 km of path at 0.1 m/s); beyond it a trial is a hang.
constexpr double kMaxTrialS = 100.0 * 24.0 * 3600.0;

void check(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "scenario_fuzzer: broken: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  sim::Scenario sc;
  try {
    sc = sim::scenario_from_yaml_string(yaml, "fuzz.yaml");
  } catch (const sim::ScenarioError&) {
    return 0;  // refused, with the one-line message the CLI prints
  }

  const bool walks =
      sc.kind == sim::ScenarioKind::kWalk || sc.kind == sim::ScenarioKind::kTreadmill;
  if (walks) {
    sim::Path path;
    try {
      path = sim::Path(sc.segments, sc.start);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "scenario_fuzzer: accepted path refused by Path: %s\n", e.what());
      std::abort();
    }
    check(std::isfinite(path.length_m()) && path.length_m() > 0.0,
          "path length not finite and > 0");
    constexpr int kSamples = 32;
    for (int i = -1; i <= kSamples + 1; ++i) {
      const double s_m = path.length_m() * static_cast<double>(i) / kSamples;
      const sim::PathPoint p = path.at(s_m);
      check(std::isfinite(p.p_world_m.x()) && std::isfinite(p.p_world_m.y()) &&
                std::isfinite(p.z_m) && std::isfinite(p.heading_rad),
            "path point not finite");
    }
  }
  const double end_s = sc.duration_s > 0.0 ? sc.duration_s : 600.0;
  for (int i = 0; i <= 32; ++i) {
    const double t_s = end_s * static_cast<double>(i) / 32.0;
    check(std::isfinite(sc.speed.speed_at(t_s, 1.0)), "speed_at not finite");
    const canefollow::Vec3 cmd = sc.bench_command(t_s);
    check(std::isfinite(cmd.x()) && std::isfinite(cmd.y()) && std::isfinite(cmd.z()),
          "bench_command not finite");
  }
  check(std::isfinite(sc.bench_duration_s()), "bench_duration_s not finite");

  try {
    sim::SimWorld world(canefollow::default_config(), sc, sim::subject_by_name("P1"),
                        sim::Ground::kAsphalt, 1);
    check(std::isfinite(world.duration_s()) && world.duration_s() >= 0.0 &&
              world.duration_s() <= kMaxTrialS,
          "world duration_s not finite or beyond 100 days");
    const canefollow::WheelSpeeds still{};
    for (int i = 0; i < 5; ++i) world.step(0.002, still);
    const sim::WorldTruth& truth = world.truth();
    check(std::isfinite(truth.X_world_body.x) && std::isfinite(truth.X_world_pelvis.x) &&
              std::isfinite(truth.X_world_pelvis.y) && std::isfinite(truth.handle_force_n.norm()),
          "world truth not finite");
  } catch (const std::invalid_argument&) {
    return 0;  // does not fit this subject or configuration
  }
  return 0;
}
