#pragma once
// RAII ownership of HDF5 C API identifiers: a Handle closes its id exactly once, with the close
// function of its kind, so an exception thrown half-way through a write leaks nothing. Also the
// two pieces of error plumbing every caller needs: silencing HDF5's own stderr dump (oedo reports
// errors itself, with the file path) and the text of the innermost error on HDF5's stack.
#include <hdf5.h>

#include <string>
#include <utility>

namespace oedo::h5 {

class Handle {
 public:
  using Closer = herr_t (*)(hid_t);

  Handle() = default;
  Handle(hid_t id, Closer closer) noexcept : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      close();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { close(); }

  hid_t get() const noexcept { return id_; }
  bool valid() const noexcept { return id_ >= 0; }
  explicit operator bool() const noexcept { return valid(); }

  /// Closes now and returns HDF5's status: closing a file is where buffered data reaches the
  /// disk, so a writer must be able to see that failure instead of losing it in a destructor.
  herr_t close() noexcept {
    herr_t status = 0;
    if (valid() && closer_ != nullptr) status = closer_(id_);
    id_ = H5I_INVALID_HID;
    return status;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

inline Handle file_handle(hid_t id) noexcept { return {id, H5Fclose}; }
inline Handle group_handle(hid_t id) noexcept { return {id, H5Gclose}; }
inline Handle dataset_handle(hid_t id) noexcept { return {id, H5Dclose}; }
inline Handle dataspace_handle(hid_t id) noexcept { return {id, H5Sclose}; }
inline Handle attribute_handle(hid_t id) noexcept { return {id, H5Aclose}; }
inline Handle datatype_handle(hid_t id) noexcept { return {id, H5Tclose}; }
inline Handle plist_handle(hid_t id) noexcept { return {id, H5Pclose}; }

/// Turns off HDF5's automatic error printing for its lifetime and restores the previous handler.
class ErrorSilencer {
 public:
  ErrorSilencer() noexcept {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~ErrorSilencer() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  ErrorSilencer(const ErrorSilencer&) = delete;
  ErrorSilencer& operator=(const ErrorSilencer&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// The most specific message on the current HDF5 error stack, or "" if it is empty. Call it
/// right after the failing call: every HDF5 API call clears the stack on entry.
std::string error_text();

}  // namespace oedo::h5
