#pragma once
// Recycles CHOLMOD's large blocks. Past glibc's mmap threshold (32 MiB, heap_tuning.hpp) every block
// is a fresh mapping whose pages the kernel faults in and zero-fills one at a time, and CHOLMOD
// allocates such blocks again and again: a factor's values after every symbolic analysis, the
// supernodal update workspace at every factorization. At N = 32000 that was 68.7 million minor
// faults over the first pressure. Serving every block from the heap instead (M_MMAP_MAX = 0) left
// holes that nearly doubled the peak memory at N = 8000 (bench/README.md). Here a freed large block
// is kept, a few at a time, and handed to the next request it fits; a request none fits empties the
// cache before it maps its own block, so the cache never holds memory past the moment a block of a
// new size is needed. At N = 8000 it took 73 % of the first pressure's minor faults and a third of
// its system time, with the same peak (bench/README.md, session 18).
#include <cstddef>
#include <mutex>
#include <vector>

namespace oedo::detail {

struct BlockCacheStatistics {
  long hits = 0;    ///< large requests served by a kept block
  long misses = 0;  ///< large requests that mapped a new one
  std::size_t cached_bytes = 0;
};

class BlockCache {
 public:
  /// Blocks of at least `large` bytes are kept when freed; smaller ones go straight to malloc/free.
  explicit BlockCache(std::size_t large) : large_(large) {}
  ~BlockCache();
  BlockCache(const BlockCache&) = delete;
  BlockCache& operator=(const BlockCache&) = delete;

  void* allocate(std::size_t bytes);
  void* allocate_zeroed(std::size_t count, std::size_t size);
  void* reallocate(void* p, std::size_t bytes);
  void release(void* p);
  BlockCacheStatistics statistics() const;

  /// A kept block serves requests down to this fraction of its capacity: above it the unused tail
  /// is a small part of pages the process holds anyway.
  static constexpr double kShrinkFit = 0.8;
  /// New large blocks get this much more capacity than asked for: a factor whose pattern grew a
  /// little then fits the block of the last one. Pages that are never touched cost no memory.
  static constexpr double kHeadroom = 1.125;
  static constexpr std::size_t kMaxKept = 4;

 private:
  struct Kept {
    void* block;
    std::size_t capacity;
  };
  /// A kept block for the request, or nullptr after emptying the cache (a miss).
  void* take_kept(std::size_t bytes);
  static std::size_t capacity_for(std::size_t bytes);
  void empty_locked();

  std::size_t large_;
  mutable std::mutex mutex_;
  std::vector<Kept> kept_;  ///< oldest first
  BlockCacheStatistics stats_;
};

/// Routes SuiteSparse's (CHOLMOD's) allocations through one process-wide BlockCache of blocks of
/// 32 MiB and more. Idempotent; it must run before the first CHOLMOD call, so CholmodCommon calls
/// it before cholmod_start (a block allocated before it would be freed through it).
void install_cholmod_block_cache();
BlockCacheStatistics cholmod_block_cache_statistics();

}  // namespace oedo::detail
