// serial_regions (src/solve/serial_regions.hpp): OpenMP regions that get one thread run as plain
// calls, every other as libgomp runs it, with the same bits either way.
#include <gtest/gtest.h>

#include <omp.h>

#include <cstring>
#include <thread>
#include <vector>

#include "oedo/solve/blas_library.hpp"
#include "solve/serial_regions.hpp"
#include "support/supernodal_factorization.hpp"

namespace oedo::detail {
namespace {

/// x = A^-1 b by a supernodal LL', with the regions inline or not; *regions: how many ran inline
/// during the factorization (in any thread).
Eigen::VectorXd solve_with(bool inline_regions, const Eigen::SparseMatrix<double>& h, long* regions = nullptr) {
  set_serial_regions_inline(inline_regions);
  testing::SupernodalFactorization f(h);
  const long before = serial_regions_run_inline();
  EXPECT_EQ(f.factorize(0.0), FactorStatus::ok);
  if (regions) *regions = serial_regions_run_inline() - before;
  Eigen::VectorXd x = f.solve();
  set_serial_regions_inline(true);
  return x;
}

// CHOLMOD's parallel loops (one thread inside oedo's calls) run as plain calls: the program's own
// GOMP_parallel took the binding ahead of libgomp's. Without it the factorization's regions would go
// through libgomp, which counts none here.
TEST(SerialRegions, CholmodsOneThreadLoopsRunAsPlainCallsWithTheSameBits) {
  const Eigen::SparseMatrix<double> h = testing::grid_laplacian_upper(14);
  long inline_regions = 0, libgomp_regions = 0;
  const Eigen::VectorXd plain = solve_with(true, h, &inline_regions);
  const Eigen::VectorXd team = solve_with(false, h, &libgomp_regions);
  EXPECT_GT(inline_regions, 0);
  EXPECT_EQ(libgomp_regions, 0);
  ASSERT_EQ(plain.size(), team.size());
  ASSERT_GT(plain.size(), 0);
  EXPECT_EQ(std::memcmp(plain.data(), team.data(), sizeof(double) * plain.size()), 0);
}

// Two factorizations at once on threads of their own (as ShiftSpeculation runs them): each keeps
// its loops inline and its bits, and the last to finish restores max-active-levels.
TEST(SerialRegions, TwoFactorizationsAtOnceKeepTheirBitsAndRestoreTheIcv) {
  if (!blas_allows_concurrent_calls()) GTEST_SKIP() << "this BLAS may not be called by two threads: " << blas_library();
  const Eigen::SparseMatrix<double> h = testing::grid_laplacian_upper(14);
  const Eigen::VectorXd alone = solve_with(true, h);
  const int levels = omp_get_max_active_levels();
  for (int round = 0; round < 5; ++round) {
    testing::SupernodalFactorization a(h), b(h);
    Eigen::VectorXd x[2];
    auto solve = [](testing::SupernodalFactorization& f, Eigen::VectorXd& into) {
      EXPECT_EQ(f.factorize(0.0), FactorStatus::ok);
      into = f.solve();
    };
    {
      std::jthread first([&] { solve(a, x[0]); }), second([&] { solve(b, x[1]); });
    }
    for (const Eigen::VectorXd& v : x) {
      ASSERT_EQ(v.size(), alone.size());
      EXPECT_EQ(std::memcmp(v.data(), alone.data(), sizeof(double) * v.size()), 0);
    }
    EXPECT_EQ(omp_get_max_active_levels(), levels);
  }
}

// A region that may have two threads still gets them from libgomp, and so does one nested in a
// team of two (inline, its loops would split their work by that team and do a part); a region
// asking for one thread, or opened where no active level is left, outside any team, runs inline.
TEST(SerialRegions, OnlyRegionsOfOneThreadOutsideLargerTeamsRunInline) {
  ASSERT_TRUE(serial_regions_inline());
  const int saved = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  long before = serial_regions_run_inline();
  int team = 0, nested = 0, nested_id = -1;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    team = omp_get_num_threads();
    if (omp_get_thread_num() == 0) {
#pragma omp parallel num_threads(2)
      {
        nested = omp_get_num_threads();
        nested_id = omp_get_thread_num();
      }
    }
  }
  EXPECT_EQ(team, 2);
  EXPECT_EQ(nested, 1);
  EXPECT_EQ(nested_id, 0);
  EXPECT_EQ(serial_regions_run_inline(), before);

  int single = 0;
#pragma omp parallel num_threads(1)
  single = omp_get_num_threads();
  EXPECT_EQ(single, 1);
  EXPECT_EQ(serial_regions_run_inline(), before + 1);

  omp_set_max_active_levels(0);
  int serial = 0, serial_id = -1;
#pragma omp parallel num_threads(2)
  {
    serial = omp_get_num_threads();
    serial_id = omp_get_thread_num();
  }
  EXPECT_EQ(serial, 1);
  EXPECT_EQ(serial_id, 0);
  EXPECT_EQ(serial_regions_run_inline(), before + 2);
  omp_set_max_active_levels(saved);
}

}  // namespace
}  // namespace oedo::detail
