// blas_library (oedo/solve/blas_library.hpp): the test binary runs CHOLMOD, hence a BLAS, so the
// function must name a shared library that exists, and the same one the factorization calls.
#include <gtest/gtest.h>

#include <cstdlib>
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

}  // namespace
}  // namespace oedo
