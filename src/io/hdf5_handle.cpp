// The innermost message of HDF5's error stack, for exceptions that say why a call failed
// ("unable to open file: ... errno = 2") rather than only that it did.
#include "oedo/io/hdf5_handle.hpp"

namespace oedo::h5 {

namespace {
herr_t keep_first(unsigned n, const H5E_error2_t* error, void* out) {
  // Walking upward, the first entry is where the failure was detected: the most specific text.
  if (n == 0 && error->desc != nullptr) *static_cast<std::string*>(out) = error->desc;
  return 0;
}
}  // namespace

std::string error_text() {
  std::string text;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, keep_first, &text);
  return text;
}

}  // namespace oedo::h5
