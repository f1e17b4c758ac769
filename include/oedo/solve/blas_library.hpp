#pragma once
// Which BLAS this process runs on. CHOLMOD's supernodal factorization spends most of a Newton
// iteration inside BLAS, and Debian picks the library at run time (update-alternatives), so the
// same binary runs about 3x slower on the reference BLAS than on OpenBLAS (bench/README.md).
// Benchmarks and `oedo --version` print it, so that a timing always says what it was measured on.
#include <string>

namespace oedo {

/// The resolved path of the shared library that provides dgemm_ in this process (for example
/// /usr/lib/x86_64-linux-gnu/openblas-serial/libblas.so.3), or "unknown" if none is loaded.
std::string blas_library();

}  // namespace oedo
