#include "serial_regions.hpp"

#include <dlfcn.h>
#include <omp.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace oedo::detail {
namespace {

std::atomic<bool> inline_on{true};
std::atomic<long> run_inline{0};

using ParallelEntry = void (*)(void (*)(void*), void*, unsigned, unsigned);

ParallelEntry libgomp_parallel() {
  static const ParallelEntry entry = [] {
    auto* found = reinterpret_cast<ParallelEntry>(dlsym(RTLD_NEXT, "GOMP_parallel"));
    if (!found) {
      std::fputs("oedo: libgomp's GOMP_parallel not found (an OpenMP runtime other than GCC's?)\n", stderr);
      std::abort();
    }
    return found;
  }();
  return entry;
}

}  // namespace

void set_serial_regions_inline(bool on) { inline_on.store(on, std::memory_order_relaxed); }
bool serial_regions_inline() { return inline_on.load(std::memory_order_relaxed); }
long serial_regions_run_inline() { return run_inline.load(std::memory_order_relaxed); }

}  // namespace oedo::detail

/// GCC's call for `#pragma omp parallel` (libgomp's ABI since GCC 4.9): `num_threads` is the clause's
/// value, 1 for a false `if` clause, 0 for neither. One thread is certain when one is asked for or
/// when the enclosing active regions already reach max-active-levels (0 inside a CHOLMOD call).
/// Only where the caller is a team of one itself (outside any region, or in a region of one): the
/// body's loops share their iterations by omp_get_num_threads() and omp_get_thread_num(), which
/// inside a thread of a larger team would still name that team, and the body would do a part only.
extern "C" void GOMP_parallel(void (*body)(void*), void* data, unsigned num_threads, unsigned flags) {
  using namespace oedo::detail;
  if (inline_on.load(std::memory_order_relaxed) && omp_get_num_threads() == 1 &&
      (num_threads == 1 || omp_get_active_level() >= omp_get_max_active_levels())) {
    run_inline.fetch_add(1, std::memory_order_relaxed);
    body(data);
    return;
  }
  libgomp_parallel()(body, data, num_threads, flags);
}
