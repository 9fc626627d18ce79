#pragma once
// A tick's frames detected side by side (detector.workers): a fixed pool of threads, each
// worker with detectors of its own (a libapriltag detector serves one thread at a time). The
// caller plans (TrackingPlanner) and hands over one job per frame; run() returns when every
// job is done, each job's detections in its own output, so they do not depend on which worker
// ran it or when.
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "canefollow/perception/detector.hpp"
#include "canefollow/perception/tracking_detector.hpp"

namespace canefollow {

/// The largest detector.workers the parameter table allows.
inline constexpr int kMaxDetectWorkers = 16;

/// One frame's detection: `plan` on `image` (the whole frame, or its windows), the detections
/// appended to `out`. The image and the output stay valid, and untouched by the caller, until
/// run() returns; no two jobs of a run share an output.
struct DetectJob {
  const cv::Mat* image = nullptr;
  int camera = -1;
  CameraDetectionPlan plan;
  std::vector<TagDetection>* out = nullptr;
};

class DetectPool {
 public:
  /// `workers` (1..kMaxDetectWorkers) workers: the calling thread and workers - 1 threads,
  /// started here. Each has a detector of `full` and, when given, one of `window` (the
  /// tracking windows). Throws std::invalid_argument for an invalid family or configuration.
  DetectPool(const std::string& family, const DetectorConfig& full,
             const std::optional<DetectorConfig>& window, int workers);
  /// Stops and joins the threads.
  ~DetectPool();
  DetectPool(const DetectPool&) = delete;
  DetectPool& operator=(const DetectPool&) = delete;

  /// Runs every job and returns when all are done; the caller's thread runs jobs too. Jobs
  /// are taken in the given order (the expensive ones first make the tick shortest). A plan
  /// that is not `full` needs the window detectors (without them the frame is searched in
  /// full). If jobs threw, rethrows the exception of the first of them in job order, after
  /// every other job has finished; the pool stays usable. Allocates nothing itself.
  void run(std::span<const DetectJob> jobs);

  int workers() const { return static_cast<int>(workers_.size()); }
  /// Threads started (workers - 1).
  int threads() const { return static_cast<int>(threads_.size()); }

 private:
  struct Worker {
    Detector full;
    std::optional<Detector> window;
  };
  void thread_main(std::size_t worker);
  void drain(std::size_t worker);
  void run_job(Worker& w, const DetectJob& job, std::size_t index) noexcept;

  std::vector<Worker> workers_;  // [0]: the caller's
  std::vector<std::thread> threads_;

  // The run being worked on, all under mutex_. A thread takes the next job while one is left
  // (whichever run it woke for: it only ever sees the current run's jobs), and run() returns
  // once every job is taken and none is running, so no thread touches a job after that.
  std::mutex mutex_;
  std::condition_variable wake_;  // a job to take, or stop
  std::condition_variable idle_;  // the last running job finished
  std::span<const DetectJob> jobs_;
  std::size_t next_job_ = 0;
  int running_ = 0;  // jobs taken by the threads and not yet finished
  bool stop_ = false;
  std::size_t first_error_job_ = 0;
  std::exception_ptr first_error_;
};

}  // namespace canefollow
