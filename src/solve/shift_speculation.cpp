#include "shift_speculation.hpp"

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace oedo::detail {
namespace {

/// The thread the spare factorizations run on, one for the process, outside any OpenMP team. A
/// thread started per pair cost every pair about 9 ms more (OpenBLAS sets up each new thread's
/// buffers afresh): the first passes took 106.9 s of wall against 63.9 s (bench/README.md, session 28).
/// One job at a time: oedo runs one Newton minimization at a time.
class SpareThread {
 public:
  static SpareThread& instance() {
    static SpareThread thread;
    return thread;
  }
  /// Runs `job` on the thread; `wait` returns once it has.
  void start(std::function<void()> job) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      job_ = std::move(job);
      done_ = false;
    }
    wake_.notify_all();
  }
  void wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait(lock, [this] { return done_; });
  }

 private:
  SpareThread() : thread_([this] { serve(); }) {}
  ~SpareThread() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  void serve() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [this] { return stop_ || job_; });
      if (stop_) return;
      std::function<void()> job = std::move(job_);
      job_ = nullptr;
      lock.unlock();
      job();
      lock.lock();
      done_ = true;
      wake_.notify_all();
    }
  }

  std::mutex mutex_;
  std::condition_variable wake_;
  std::function<void()> job_;
  bool done_ = true, stop_ = false;
  std::thread thread_;  ///< last: it starts serving once the members above exist
};

}  // namespace

ShiftSpeculation::ShiftSpeculation() : common_(true), factor_(common_.get()) {}

ShiftSpeculation::~ShiftSpeculation() {
  if (a_) cholmod_free_sparse(&a_, common_.get());
}

FactorStatus ShiftSpeculation::factorize_pair(UpperBlockMatrix& matrix, CholmodFactor& factor,
                                              const Eigen::SparseMatrix<double>& h, const std::vector<char>& pinned,
                                              const Eigen::VectorXd& diag, double mu, double next) {
  ready_ = false;
  // A new analysis means a new pattern: copy both (once per analysis, a small part of a
  // factorization's cost).
  if (factor_.generation() != factor.generation() || !a_) {
    if (a_) cholmod_free_sparse(&a_, common_.get());
    a_ = cholmod_copy_sparse(const_cast<cholmod_sparse*>(matrix.get()), common_.get());
    if (!a_ || !factor_.copy_analysis(factor)) {
      if (a_) cholmod_free_sparse(&a_, common_.get());
      matrix.fill(h, Eigen::VectorXd(), pinned, mu * diag);
      return factor.factorize(matrix.get());
    }
  }
  FactorStatus second = FactorStatus::fatal;
  // The spare on a thread outside any OpenMP team, as the caller is: in both, CHOLMOD's loops run
  // as plain calls (serial_regions.hpp), which in a team of two they could not.
  SpareThread& spare = SpareThread::instance();
  spare.start([&] {
    fill_upper(a_, h, Eigen::VectorXd(), pinned, next * diag);
    second = factor_.factorize(a_);
  });
  FactorStatus first = FactorStatus::fatal;
  try {
    matrix.fill(h, Eigen::VectorXd(), pinned, mu * diag);
    first = factor.factorize(matrix.get());
  } catch (...) {
    spare.wait();  // the job refers to this frame
    throw;
  }
  spare.wait();
  ++factorizations_;
  ready_ = true;
  ready_mu_ = next;
  ready_status_ = second;
  return first;
}

}  // namespace oedo::detail
