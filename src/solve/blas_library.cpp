// The loaded BLAS, found through the dynamic linker: the object that defines dgemm_, with its
// alternatives symlinks resolved (libblas.so.3 -> /etc/alternatives/... -> the real directory).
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

}  // namespace oedo
