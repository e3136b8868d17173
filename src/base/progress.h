// base/progress.h: progress reports for long parallel work (RayOptions::
// progress in rays.cpp, RenderOptions::progress in extras/render.cpp). The
// workers count what they finish; a report goes out at most about every
// 0.1 s (skipped while another is in flight) and once at the end, never two
// at once.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>

namespace litbake::detail {

class ThrottledProgress {
 public:
  using Clock = std::chrono::steady_clock;
  // report(done, total, seconds since `start`); empty: nothing is reported.
  using Report = std::function<void(std::uint64_t done, std::uint64_t total, double elapsed_s)>;
  ThrottledProgress(Report report, Clock::time_point start, std::uint64_t total)
      : report_(std::move(report)), start_(start), total_(total) {}

  void add(std::uint64_t n) { done_ += n; }
  // `final`: the work is done; reports done == total, waiting for a report in flight.
  void report(bool final) {
    if (!report_) return;
    const double now = std::chrono::duration<double>(Clock::now() - start_).count();
    if (!final && now - last_report_.load() < 0.1) return;
    std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
    if (final) lock.lock();
    else if (!lock.try_lock()) return;
    last_report_ = now;
    report_(final ? total_ : done_.load(), total_, now);
  }

 private:
  Report report_;
  Clock::time_point start_;
  std::uint64_t total_;
  std::atomic<std::uint64_t> done_{0};
  std::mutex mutex_;
  std::atomic<double> last_report_{0.0};
};

}  // namespace litbake::detail
