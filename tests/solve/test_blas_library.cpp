// blas_library (oedo/solve/blas_library.hpp): the test binary runs CHOLMOD, hence a BLAS, so the
// function must name a shared library that exists, and the same one the factorization calls.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <random>
#include <thread>
#include <vector>
#include <filesystem>
#include <string>

#include "oedo/solve/blas_library.hpp"

namespace oedo {
namespace {

TEST(BlasLibrary, NamesTheLoadedSharedLibraryThatExistsOnDisk) {
  const std::string path = blas_library();
  ASSERT_NE(path, "unknown");
  EXPECT_TRUE(std::filesystem::path(path).is_absolute()) << path;
  EXPECT_TRUE(std::filesystem::exists(path)) << path;
  EXPECT_NE(path.find(".so"), std::string::npos) << path;
}

// Debian's OpenBLAS lives under an openblas-* directory; there the kernel family must be found
// (through openblas_get_corename) and named in the header line, with who chose it.
TEST(BlasLibrary, OpenBlasNamesItsKernelsAndWhoChoseThem) {
  const std::string path = blas_library();
  if (path.find("openblas") == std::string::npos) GTEST_SKIP() << "not OpenBLAS: " << path;
  const std::string kernels = blas_kernels();
  ASSERT_FALSE(kernels.empty());
  const std::string line = blas_description();
  EXPECT_EQ(line.rfind(path, 0), 0u) << line;
  EXPECT_NE(line.find("OpenBLAS " + kernels + " kernels"), std::string::npos) << line;
  const char* forced = std::getenv("OPENBLAS_CORETYPE");
  EXPECT_NE(line.find((forced && *forced) ? "OPENBLAS_CORETYPE" : "its own choice"), std::string::npos) << line;
}

// Newton factorizes two shifts at once only on a BLAS that allows it (ShiftSpeculation): there,
// two threads running the same products must each get the bits one thread alone gets. Debian's
// serial OpenBLAS fails this (a few results in 6000 differ, session 27) and must say so.
TEST(BlasLibrary, ConcurrentCallsRepeatTheBitsOfOneThreadWhereAllowed) {
  using Dgemm = void (*)(const char*, const char*, const int*, const int*, const int*, const double*, const double*,
                         const int*, const double*, const int*, const double*, double*, const int*);
  const auto dgemm = reinterpret_cast<Dgemm>(dlsym(RTLD_DEFAULT, "dgemm_"));
  ASSERT_NE(dgemm, nullptr);
  if (!blas_allows_concurrent_calls()) {
    EXPECT_NE(blas_library().find("openblas-serial"), std::string::npos) << blas_library();
    GTEST_SKIP() << "two threads may not call " << blas_library();
  }
  keep_blas_on_one_thread();
  const int n = 160;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> a(n * n), b(n * n), alone(n * n);
  for (double& x : a) x = u(rng);
  for (double& x : b) x = u(rng);
  const double one = 1.0, zero = 0.0;
  dgemm("N", "N", &n, &n, &n, &one, a.data(), &n, b.data(), &n, &zero, alone.data(), &n);
  int differing[2] = {0, 0};
  auto run = [&](int t) {
    std::vector<double> c(n * n);
    for (int r = 0; r < 1500; ++r) {
      dgemm("N", "N", &n, &n, &n, &one, a.data(), &n, b.data(), &n, &zero, c.data(), &n);
      if (std::memcmp(c.data(), alone.data(), sizeof(double) * c.size()) != 0) ++differing[t];
    }
  };
  std::thread first(run, 0), second(run, 1);
  first.join();
  second.join();
  EXPECT_EQ(differing[0], 0);
  EXPECT_EQ(differing[1], 0);
}

}  // namespace
}  // namespace oedo
