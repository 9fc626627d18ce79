#pragma once
// Test 1 (bench-velocity, docs/scenarios.md): the base alone follows the scenario's sinusoidal
// body-velocity profiles through eq. 12 and the wheel-speed saturation (no person, no limiter:
// the bench measures the base). The bench runs through the one loop (run_following): the
// loop ticks, reads the cameras and the base and is logged as in any trial, but the base is
// sent the profile's command (RunLimits::command_source) instead of the loop's. The summary
// holds the mean absolute velocity error per profile segment (the paper's Fig. 4(A)).
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/kinematics/mecanum.hpp"
#include "canefollow/metrics/error_stats.hpp"
#include "canefollow/runtime/following_loop.hpp"
#include "sim_trial.hpp"

namespace canefollow {

class McapRecorder;
class TrialWriter;
namespace sim {
class SimWorld;
}  // namespace sim

class VelocityBench final : public WheelCommandSource, public TickObserver {
 public:
  /// `writer`: the output folder, or none.
  VelocityBench(const Config& cfg, const sim::SimWorld& world, TrialWriter* writer);

  /// The profile's command at the loop's time `t_s` (the profile runs on the host's clock,
  /// as a bench's command generator does), saturated by eq. 12; remembered for the tick's log.
  WheelCommand command(double t_s, const TickRecord& record) override;
  /// Logs the tick (the loop's row with the command the bench sent) and scores the realised
  /// body twist against the profile.
  void on_tick(const TickRecord& rec) override;
  /// The bench's results into the summary: ticks, maxima, velocity tracking, loop and link.
  void fill(TrialResult& r) const;

  double last_t_s() const { return t_last_s_; }
  void set_mcap(McapRecorder* mcap) { mcap_ = mcap; }  // run.mcap beside log.csv, or none

 private:
  const Config& cfg_;
  const sim::SimWorld& world_;
  TrialWriter* writer_;
  McapRecorder* mcap_ = nullptr;
  MecanumKinematics ik_;
  // What command() sent this tick: the profile's twist, saturated, and its wheel command.
  Vec3 v_profile_ = Vec3::Zero();
  SaturatedCommand sent_;
  WheelCommand wheels_;
  std::vector<ErrorAccumulator> segments_;  // one per profile segment
  long ticks_ = 0;
  double t_last_s_ = 0.0;
  double max_speed_mps_ = 0.0, max_true_speed_mps_ = 0.0;
  BaseStatus last_status_;
  LoopStats loop_;
  TimingCollector timing_;
  double next_flush_s_ = 1.0;
};

}  // namespace canefollow
