// Both thresholds must be set: fixing either one alone turns off glibc's dynamic mmap threshold
// and leaves the other at its default, which faults more than the defaults did (measured: the
// trim threshold alone 1.68 million minor faults over those ten steps, the mmap threshold alone
// 349000, both 16500, none 115700).
#include "oedo/solve/heap_tuning.hpp"

#include <malloc.h>

namespace oedo {

bool keep_freed_heap_memory() {
  constexpr int kTrimThreshold = 1 << 30;
  const bool mmap_set = mallopt(M_MMAP_THRESHOLD, kMmapThreshold) == 1;
  const bool trim_set = mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1;
  return mmap_set && trim_set;
}

}  // namespace oedo
