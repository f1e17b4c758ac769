#include "block_cache.hpp"

#include "oedo/solve/heap_tuning.hpp"

#include <SuiteSparse_config.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>

namespace oedo::detail {
namespace {

/// Every block carries its capacity in front of it, so that release() knows where it belongs; 16
/// bytes keep malloc's alignment.
constexpr std::size_t kHeader = 16;

std::size_t& capacity_of(void* user) { return *reinterpret_cast<std::size_t*>(static_cast<char*>(user) - kHeader); }

void* with_header(void* raw, std::size_t capacity) {
  if (!raw) return nullptr;
  *static_cast<std::size_t*>(raw) = capacity;
  return static_cast<char*>(raw) + kHeader;
}

void* raw_of(void* user) { return static_cast<char*>(user) - kHeader; }

}  // namespace

BlockCache::~BlockCache() {
  const std::lock_guard<std::mutex> lock(mutex_);
  empty_locked();
}

void BlockCache::empty_locked() {
  for (const Kept& k : kept_) std::free(raw_of(k.block));
  kept_.clear();
  stats_.cached_bytes = 0;
}

void* BlockCache::take_kept(std::size_t bytes) {
  const std::lock_guard<std::mutex> lock(mutex_);
  // The smallest kept block the request fits.
  auto best = kept_.end();
  for (auto it = kept_.begin(); it != kept_.end(); ++it)
    if (it->capacity >= bytes && static_cast<double>(bytes) >= kShrinkFit * static_cast<double>(it->capacity) &&
        (best == kept_.end() || it->capacity < best->capacity))
      best = it;
  if (best == kept_.end()) {
    ++stats_.misses;
    empty_locked();
    return nullptr;
  }
  void* block = best->block;
  stats_.cached_bytes -= best->capacity;
  kept_.erase(best);
  ++stats_.hits;
  return block;
}

std::size_t BlockCache::capacity_for(std::size_t bytes) {
  return static_cast<std::size_t>(kHeadroom * static_cast<double>(bytes));
}

void* BlockCache::allocate(std::size_t bytes) {
  if (bytes > std::numeric_limits<std::size_t>::max() / 2) return nullptr;
  if (bytes < large_) return with_header(std::malloc(bytes + kHeader), bytes);
  if (void* kept = take_kept(bytes)) return kept;
  const std::size_t capacity = capacity_for(bytes);
  return with_header(std::malloc(capacity + kHeader), capacity);
}

void* BlockCache::allocate_zeroed(std::size_t count, std::size_t size) {
  if (size != 0 && count > std::numeric_limits<std::size_t>::max() / 2 / size) return nullptr;
  const std::size_t bytes = count * size;
  if (bytes < large_) return with_header(std::calloc(bytes + kHeader, 1), bytes);
  if (void* kept = take_kept(bytes)) return std::memset(kept, 0, bytes);
  // A fresh block from calloc is zero without a write: its new pages are.
  const std::size_t capacity = capacity_for(bytes);
  return with_header(std::calloc(capacity + kHeader, 1), capacity);
}

void* BlockCache::reallocate(void* p, std::size_t bytes) {
  if (!p) return allocate(bytes);
  const std::size_t old = capacity_of(p);
  if (old < large_ && bytes < large_) {
    void* raw = std::realloc(raw_of(p), bytes + kHeader);
    return with_header(raw, bytes);
  }
  if (bytes <= old && old >= large_ && static_cast<double>(bytes) >= kShrinkFit * static_cast<double>(old)) return p;
  void* moved = allocate(bytes);
  if (!moved) return nullptr;  // p stays valid, as realloc leaves it
  std::memcpy(moved, p, std::min(old, bytes));
  release(p);
  return moved;
}

void BlockCache::release(void* p) {
  if (!p) return;
  const std::size_t capacity = capacity_of(p);
  if (capacity < large_) {
    std::free(raw_of(p));
    return;
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  kept_.push_back({p, capacity});
  stats_.cached_bytes += capacity;
  if (kept_.size() > kMaxKept) {
    std::free(raw_of(kept_.front().block));
    stats_.cached_bytes -= kept_.front().capacity;
    kept_.erase(kept_.begin());
  }
}

BlockCacheStatistics BlockCache::statistics() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

namespace {

/// The mmap threshold keep_freed_heap_memory sets: below it freed blocks stay in the heap anyway.
constexpr std::size_t kLargeBlock = kMmapThreshold;

/// Never destroyed: CHOLMOD objects with static lifetime may free their blocks after main returns.
BlockCache& cholmod_cache() {
  static BlockCache* cache = new BlockCache(kLargeBlock);
  return *cache;
}

void* cache_malloc(std::size_t bytes) { return cholmod_cache().allocate(bytes); }
void* cache_calloc(std::size_t count, std::size_t size) { return cholmod_cache().allocate_zeroed(count, size); }
void* cache_realloc(void* p, std::size_t bytes) { return cholmod_cache().reallocate(p, bytes); }
void cache_free(void* p) { cholmod_cache().release(p); }

}  // namespace

void install_cholmod_block_cache() {
  static std::once_flag once;
  std::call_once(once, [] {
    SuiteSparse_config.malloc_func = cache_malloc;
    SuiteSparse_config.calloc_func = cache_calloc;
    SuiteSparse_config.realloc_func = cache_realloc;
    SuiteSparse_config.free_func = cache_free;
  });
}

BlockCacheStatistics cholmod_block_cache_statistics() { return cholmod_cache().statistics(); }

}  // namespace oedo::detail
