#include "canefollow/runtime/detect_pool.hpp"

#include <algorithm>
#include <utility>

#include "canefollow/geometry/expects.hpp"

namespace canefollow {

DetectPool::DetectPool(const std::string& family, const DetectorConfig& full,
                       const std::optional<DetectorConfig>& window, int workers) {
  CF_EXPECTS(workers >= 1 && workers <= kMaxDetectWorkers, "detector.workers in [1, 16]");
  const int n = std::clamp(workers, 1, kMaxDetectWorkers);
  workers_.reserve(static_cast<std::size_t>(n));
  for (int w = 0; w < n; ++w) {
    Worker& worker = workers_.emplace_back(Worker{Detector(family, full), std::nullopt});
    if (window) worker.window.emplace(family, *window);
  }
  threads_.reserve(static_cast<std::size_t>(n - 1));
  try {
    for (std::size_t w = 1; w < workers_.size(); ++w)
      threads_.emplace_back(&DetectPool::thread_main, this, w);
  } catch (...) {
    // A thread that could not start: stop the ones that did before the members go.
    {
      const std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
    throw;
  }
}

DetectPool::~DetectPool() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void DetectPool::run(std::span<const DetectJob> jobs) {
  if (jobs.empty()) return;
  {
    const std::lock_guard lock(mutex_);
    jobs_ = jobs;
    next_job_ = 0;
    first_error_job_ = jobs.size();
    first_error_ = nullptr;
  }
  // A thread for each job beyond the caller's first; the caller takes jobs meanwhile, so a
  // thread slow to wake (a loaded machine) leaves its share to the caller instead of stalling
  // the tick.
  const std::size_t wake = std::min(jobs.size() - 1, threads_.size());
  for (std::size_t k = 0; k < wake; ++k) wake_.notify_one();
  drain(0);
  std::exception_ptr error;
  {
    std::unique_lock lock(mutex_);
    idle_.wait(lock, [this] { return running_ == 0; });
    jobs_ = {};
    next_job_ = 0;
    error = std::exchange(first_error_, nullptr);
  }
  if (error) std::rethrow_exception(error);
}

void DetectPool::thread_main(std::size_t worker) {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || next_job_ < jobs_.size(); });
    if (stop_) return;
    const std::size_t index = next_job_++;
    const DetectJob job = jobs_[index];
    ++running_;
    lock.unlock();
    run_job(workers_[worker], job, index);
    lock.lock();
    if (--running_ == 0) idle_.notify_one();
  }
}

void DetectPool::drain(std::size_t worker) {
  for (;;) {
    std::size_t index = 0;
    DetectJob job;
    {
      const std::lock_guard lock(mutex_);
      if (next_job_ >= jobs_.size()) return;
      index = next_job_++;
      job = jobs_[index];
    }
    run_job(workers_[worker], job, index);
  }
}

void DetectPool::run_job(Worker& w, const DetectJob& job, std::size_t index) noexcept {
  try {
    if (job.plan.full || !w.window) {
      CameraDetectionPlan whole;
      whole.full = true;
      detect_planned(*job.image, job.camera, whole, w.full, w.full, *job.out);
    } else {
      detect_planned(*job.image, job.camera, job.plan, w.full, *w.window, *job.out);
    }
  } catch (...) {
    const std::lock_guard lock(mutex_);
    if (index < first_error_job_) {
      first_error_job_ = index;
      first_error_ = std::current_exception();
    }
  }
}

}  // namespace canefollow
