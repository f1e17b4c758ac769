// The loaded BLAS, found through the dynamic linker: the object that defines dgemm_, with its
// alternatives symlinks resolved (libblas.so.3 -> /etc/alternatives/... -> the real directory).
// OpenBLAS is asked through its own openblas_get_corename, looked up the same way, so that oedo
// needs no OpenBLAS headers and runs on any BLAS.
#include "oedo/solve/blas_library.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <memory>

namespace oedo {

std::string blas_library() {
  void* symbol = dlsym(RTLD_DEFAULT, "dgemm_");
  Dl_info info{};
  if (symbol == nullptr || dladdr(symbol, &info) == 0 || info.dli_fname == nullptr) return "unknown";
  const std::unique_ptr<char, decltype(&std::free)> resolved(realpath(info.dli_fname, nullptr), &std::free);
  return resolved ? std::string(resolved.get()) : std::string(info.dli_fname);
}

std::string blas_kernels() {
  using CoreName = const char* (*)();
  const auto corename = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  const char* name = corename ? corename() : nullptr;
  return name ? std::string(name) : std::string();
}

std::string blas_description() {
  std::string line = blas_library();
  const std::string kernels = blas_kernels();
  if (kernels.empty()) return line;
  line += ", OpenBLAS " + kernels + " kernels";
  const char* forced = std::getenv("OPENBLAS_CORETYPE");
  line += (forced && *forced) ? " (set by OPENBLAS_CORETYPE)" : " (its own choice for this CPU)";
  return line;
}

void keep_blas_on_one_thread() {
  // Once per process: every CHOLMOD common asks, and the library cannot change under it.
  static const bool done = [] {
    using SetThreads = void (*)(int);
    if (const auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) set(1);
    return true;
  }();
  (void)done;
}

bool blas_allows_concurrent_calls() {
  static const bool allowed = [] {
    // openblas_get_parallel: 0 for the sequential build, 1 for pthreads, 2 for OpenMP.
    using GetParallel = int (*)();
    const auto parallel = reinterpret_cast<GetParallel>(dlsym(RTLD_DEFAULT, "openblas_get_parallel"));
    if (parallel) return parallel() != 0;
    return blas_kernels().empty();
  }();
  return allowed;
}

}  // namespace oedo
