#pragma once
// Which BLAS this process runs on. CHOLMOD's supernodal factorization spends most of a Newton
// iteration inside BLAS, and Debian picks the library at run time (update-alternatives), so the
// same binary runs about 3x slower on the reference BLAS than on OpenBLAS (bench/README.md).
// OpenBLAS in turn picks its kernels by CPU when it loads, unless OPENBLAS_CORETYPE names them:
// on this project's AMD EPYC (AVX-512) its own choice factorizes 1.2x faster than the Haswell
// kernels an inherited OPENBLAS_CORETYPE=Haswell forces. Benchmarks and `oedo --version` print
// both, so that a timing always says what it was measured on.
#include <string>

namespace oedo {

/// The resolved path of the shared library that provides dgemm_ in this process (for example
/// /usr/lib/x86_64-linux-gnu/openblas-serial/libblas.so.3), or "unknown" if none is loaded.
std::string blas_library();

/// OpenBLAS's kernel family in this process ("Haswell", "SkylakeX", ...), or "" if the BLAS
/// is not OpenBLAS.
std::string blas_kernels();

/// One line for headers: the library, and for OpenBLAS its kernels and whether OPENBLAS_CORETYPE
/// chose them ("/usr/lib/.../libblas.so.3, OpenBLAS Haswell kernels (set by OPENBLAS_CORETYPE)").
std::string blas_description();

/// Keeps a threaded OpenBLAS (Debian's pthread or OpenMP build) on the calling thread: CHOLMOD's
/// supernodes are too small for BLAS threads to pay (bench/README.md), and a factorization's bits
/// then do not depend on the machine's core count. Idempotent; nothing for any other BLAS.
void keep_blas_on_one_thread();

/// Whether two threads may call this BLAS at once and get the bits each would get alone: true for
/// OpenBLAS's threaded builds (which lock their buffers) and for BLAS other than OpenBLAS; false for
/// Debian's serial OpenBLAS, which does not lock (two threads running the same dgemm: 5 results in
/// 6000 differed; bench/README.md, sessions 17 and 27).
bool blas_allows_concurrent_calls();

}  // namespace oedo
