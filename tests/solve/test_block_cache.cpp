// BlockCache (src/solve/block_cache.hpp): CHOLMOD's large blocks are handed back to the next
// request they fit instead of being mapped afresh, and the cache never keeps memory a request of a
// new size could need.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "solve/block_cache.hpp"
#include "solve/cholmod_wrap.hpp"

namespace oedo::detail {
namespace {

constexpr std::size_t kLarge = 1 << 16;

TEST(BlockCache, AFreedLargeBlockServesTheNextRequestItFits) {
  BlockCache cache(kLarge);
  void* a = cache.allocate(4 * kLarge);
  ASSERT_NE(a, nullptr);
  cache.release(a);
  EXPECT_EQ(cache.allocate(4 * kLarge), a);  // the same size
  cache.release(a);
  EXPECT_EQ(cache.allocate(4 * kLarge - 1000), a) << "a slightly smaller one";
  cache.release(a);
  // Up to the headroom it was mapped with: a factor whose pattern grew a little.
  EXPECT_EQ(cache.allocate(static_cast<std::size_t>(4.4 * kLarge)), a);
  EXPECT_EQ(cache.statistics().hits, 3);
  EXPECT_EQ(cache.statistics().misses, 1);
  cache.release(a);
}

TEST(BlockCache, ARequestNoKeptBlockFitsEmptiesTheCacheFirst) {
  BlockCache cache(kLarge);
  void* a = cache.allocate(4 * kLarge);
  void* b = cache.allocate(2 * kLarge);
  cache.release(a);
  cache.release(b);
  EXPECT_EQ(cache.statistics().cached_bytes, static_cast<std::size_t>(BlockCache::kHeadroom * 6 * kLarge));
  void* c = cache.allocate(kLarge);  // under kShrinkFit of either: a miss
  EXPECT_EQ(cache.statistics().cached_bytes, 0u);
  EXPECT_EQ(cache.statistics().misses, 3);
  cache.release(c);
}

TEST(BlockCache, SmallBlocksAreNeverKept) {
  BlockCache cache(kLarge);
  void* a = cache.allocate(kLarge / 2);
  cache.release(a);
  EXPECT_EQ(cache.statistics().cached_bytes, 0u);
  EXPECT_EQ(cache.statistics().hits + cache.statistics().misses, 0);
}

TEST(BlockCache, ABlockHandedOutZeroedIsZeroWhetherFreshOrKept) {
  BlockCache cache(kLarge);
  auto* fresh = static_cast<unsigned char*>(cache.allocate_zeroed(5 * kLarge / 8, 8));
  ASSERT_NE(fresh, nullptr);
  for (std::size_t k = 0; k < 5 * kLarge; k += 4099) ASSERT_EQ(fresh[k], 0) << k;
  cache.release(fresh);
  auto* a = static_cast<unsigned char*>(cache.allocate(3 * kLarge));
  std::memset(a, 0xab, 3 * kLarge);
  cache.release(a);
  auto* z = static_cast<unsigned char*>(cache.allocate_zeroed(3 * kLarge / 8, 8));
  ASSERT_EQ(z, a);
  for (std::size_t k = 0; k < 3 * kLarge; k += 4099) ASSERT_EQ(z[k], 0) << k;
  EXPECT_EQ(z[3 * kLarge - 1], 0);
  cache.release(z);
}

TEST(BlockCache, ReallocationKeepsTheContentAcrossTheLargeThreshold) {
  BlockCache cache(kLarge);
  auto* p = static_cast<unsigned char*>(cache.allocate(1000));
  for (int k = 0; k < 1000; ++k) p[k] = static_cast<unsigned char>(k % 251);
  p = static_cast<unsigned char*>(cache.reallocate(p, 2 * kLarge));  // small -> large
  ASSERT_NE(p, nullptr);
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(p[k], k % 251) << k;
  p[2 * kLarge - 1] = 7;
  p = static_cast<unsigned char*>(cache.reallocate(p, 500));  // large -> small
  for (int k = 0; k < 500; ++k) ASSERT_EQ(p[k], k % 251) << k;
  EXPECT_EQ(cache.statistics().cached_bytes, static_cast<std::size_t>(BlockCache::kHeadroom * 2 * kLarge));
  cache.release(p);
}

TEST(BlockCache, KeepsAtMostKMaxKeptBlocks) {
  BlockCache cache(kLarge);
  std::vector<void*> blocks;
  for (std::size_t k = 0; k < BlockCache::kMaxKept + 2; ++k) blocks.push_back(cache.allocate(2 * kLarge));
  for (void* b : blocks) cache.release(b);
  EXPECT_EQ(cache.statistics().cached_bytes,
            static_cast<std::size_t>(BlockCache::kHeadroom * 2 * kLarge) * BlockCache::kMaxKept);
}

// CHOLMOD's own allocations go through the process-wide cache once a CholmodCommon exists: a
// factorization large enough to map its factor, repeated, reuses the factor's block.
TEST(BlockCache, CholmodFactorsOfAStoredPatternReuseTheirBlocks) {
  CholmodCommon common(true);
  // A band matrix of 1.2e6 rows and 4 superdiagonals: its factor's values alone are 48 MB, past the
  // 32 MiB threshold.
  const int n = 1200000, band = 4;
  Eigen::SparseMatrix<double> h(n, n);
  std::vector<Eigen::Triplet<double>> t;
  t.reserve((band + 1) * n);
  for (int k = 0; k < n; ++k) {
    t.emplace_back(k, k, 8.0);
    for (int b = 1; b <= band && k + b < n; ++b) t.emplace_back(k, k + b, -1.0);
  }
  h.setFromTriplets(t.begin(), t.end());
  std::vector<int> group(n);
  for (int k = 0; k < n; ++k) group[k] = k;
  UpperBlockMatrix matrix(common.get());
  matrix.update_pattern(h, group, {});
  const BlockCacheStatistics before = cholmod_block_cache_statistics();
  for (int round = 0; round < 2; ++round) {
    CholmodFactor factor(common.get());
    ASSERT_TRUE(factor.analyze(matrix.get()));
    matrix.fill(h, Eigen::VectorXd(), {}, Eigen::VectorXd());
    ASSERT_EQ(factor.factorize(matrix.get()), FactorStatus::ok);
  }
  const BlockCacheStatistics after = cholmod_block_cache_statistics();
  EXPECT_GT(after.misses, before.misses) << "the first factor's blocks were not large";
  EXPECT_GT(after.hits, before.hits) << "the second factor's blocks came from the first";
}

}  // namespace
}  // namespace oedo::detail
