// blas_library (oedo/solve/blas_library.hpp): the test binary runs CHOLMOD, hence a BLAS, so the
// function must name a shared library that exists, and the same one the factorization calls.
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace oedo
