#pragma once
// The scoring of a following trial (docs/metrics.md): a TickObserver that logs every tick
// (log.csv, detections.csv, run.mcap) with the world's truth beside the loop's estimate, and
// accumulates the summary's statistics in memory fixed at construction: the following errors
// overall and per path segment, the raw estimate's error, detection rates, the safety
// maxima and events, acquisition, camera health, stops and stumbles, users lost.
#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include "canefollow/config/config.hpp"
#include "canefollow/metrics/error_stats.hpp"
#include "canefollow/metrics/transient_metrics.hpp"
#include "canefollow/runtime/following_loop.hpp"
#include "sim_trial.hpp"

namespace canefollow {

class McapRecorder;
class TrialWriter;
namespace sim {
class SimWorld;
struct WorldTruth;
}  // namespace sim

/// Logs every tick, accumulates the summary's statistics (memory fixed at construction).
class TrialObserver final : public TickObserver {
 public:
  /// `writer`: the output folder, or none. `scored_target`: the pose the errors are measured
  /// against (body frame). `expected_duration_s` sizes the accumulators and the progress line.
  TrialObserver(const Config& cfg, const sim::SimWorld& world, TrialWriter* writer, bool quiet,
                double expected_duration_s, const Pose2& scored_target);

  void on_tick(const TickRecord& rec) override;
  /// The statistics into the summary (everything but the trial's names, timing and world).
  void fill(TrialResult& r) const;

  double last_t_s() const { return t_prev_; }
  void set_mcap(McapRecorder* mcap) { mcap_ = mcap; }  // run.mcap beside log.csv, or none

 private:
  /// The three following errors (docs/metrics.md) of one tick, overall or in a segment.
  struct Accumulators {
    explicit Accumulators(std::size_t tail_capacity)
        : tracking(tail_capacity), pointfoot(tail_capacity), self(tail_capacity) {}
    ErrorAccumulator tracking, pointfoot, self;
    void add(const Pose2& target, const sim::WorldTruth& tr, const Pose2& est);
    ErrorTriple stats() const { return {tracking.stats(), pointfoot.stats(), self.stats()}; }
  };

  void record_health(const TickRecord& rec);
  void remember_pointfoot(double t_s, const Pose2& p);
  Pose2 pointfoot_at(double t_s) const;
  void write_rows(const TickRecord& rec, const sim::WorldTruth& tr, const Pose2& truth_capture,
                  bool scored);

  const Config& cfg_;
  const sim::SimWorld& world_;
  TrialWriter* writer_;
  McapRecorder* mcap_ = nullptr;
  bool quiet_;
  double expected_duration_s_;
  Pose2 target_;
  Accumulators overall_;
  std::vector<Accumulators> segments_;
  ErrorAccumulator estimation_;
  long frames_ = 0, left_seen_ = 0, right_seen_ = 0;
  bool have_first_ = false;
  double first_distance_m_ = 0.0, last_distance_m_ = 0.0, t_first_s_ = 0.0, t_last_s_ = 0.0;
  double max_speed_ = 0.0, max_accel_ = 0.0, max_wz_ = 0.0, max_true_speed_ = 0.0;
  BodyTwist prev_cmd_{};
  double t_prev_ = 0.0;
  bool have_prev_cmd_ = false;
  std::vector<SafetyEventRecord> events_;
  std::vector<HealthEventRecord> health_events_;
  std::vector<CameraHealthRecord> cameras_;
  bool acquired_ = false;
  double t_acquired_s_ = 0.0;
  TransientTracker transients_;
  std::vector<double> user_lost_t_s_;
  std::size_t user_lost_sensing_ = 0;
  BaseStatus last_status_;
  LoopStats loop_;
  TimingCollector timing_;
  double next_progress_s_ = 0.0;
  double next_flush_s_ = 1.0;
  std::array<std::pair<double, Pose2>, 64> history_{};  // 0.53 s at 120 Hz
  std::size_t history_next_ = 0;
  std::size_t history_size_ = 0;
};

}  // namespace canefollow
