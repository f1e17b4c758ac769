#pragma once
// When a run publishes its output file (OutputFile::checkpoint). A checkpoint copies the whole file,
// which grows by a snapshot per pressure, so one after every pressure costs time quadratic in the
// pressures: a whole N = 32000 compaction would copy about 100 GB. A checkpoint is due once the run
// has gone on for kRatio times as long as the last one took: the copies then stay under 1/kRatio
// of the run's time, and a crash loses at most that much work. Where a pressure takes longer than
// kRatio copies of the file (every run but a large file of quick steps), that is every pressure.
#include <chrono>

namespace oedo {

class CheckpointPacer {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr double kRatio = 20.0;

  /// The last checkpoint ran from `start` to `end`.
  void record(Clock::time_point start, Clock::time_point end) {
    last_cost_ = end - start;
    last_end_ = end;
  }
  bool due(Clock::time_point now) const {
    return std::chrono::duration<double>(now - last_end_).count() >=
           kRatio * std::chrono::duration<double>(last_cost_).count();
  }

 private:
  Clock::duration last_cost_{};
  Clock::time_point last_end_{};
};

}  // namespace oedo
