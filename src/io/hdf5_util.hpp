#pragma once
// Private to src/io: typed attribute and dataset access for the oedo HDF5 layout. Every failure
// throws with the file's path and the object's name. A Where says how: InputError when reading a
// file the user handed us (a bad file is bad input), std::runtime_error when writing one.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "oedo/io/hdf5_handle.hpp"

namespace oedo::h5 {

struct Where {
  std::filesystem::path path;
  bool reading = true;

  /// Throws "<path>: <what>".
  [[noreturn]] void fail(const std::string& what) const;
  /// As fail(), with the innermost HDF5 error appended; call it right after the failing call.
  [[noreturn]] void fail_hdf5(const std::string& what) const;
};

/// True if every component of the absolute path `name` exists below the file (1.10's H5Lexists
/// fails, instead of answering false, when an intermediate group is missing).
bool link_exists(hid_t file, const std::string& name);
bool attribute_exists(hid_t object, const std::string& name);

Handle create_group(const Where& w, hid_t file, const std::string& name);
Handle open_group(const Where& w, hid_t file, const std::string& name);
Handle open_dataset(const Where& w, hid_t file, const std::string& name);

// Attributes. Scalars unless stated; strings are variable-length UTF-8 (h5py reads them as str).
// A write replaces an attribute of the same name.
void write_attribute(const Where& w, hid_t object, const std::string& name, double value);
void write_attribute(const Where& w, hid_t object, const std::string& name, int value);
void write_attribute(const Where& w, hid_t object, const std::string& name, std::uint64_t value);
void write_attribute(const Where& w, hid_t object, const std::string& name,
                     const std::string& value);
void write_attribute(const Where& w, hid_t object, const std::string& name,
                     const std::vector<double>& values);

// `owner` names the object in messages ("/snapshots/3").
double read_double_attribute(const Where& w, hid_t object, const std::string& owner,
                             const std::string& name);
long long read_int_attribute(const Where& w, hid_t object, const std::string& owner,
                             const std::string& name);
std::uint64_t read_u64_attribute(const Where& w, hid_t object, const std::string& owner,
                                 const std::string& name);
std::string read_string_attribute(const Where& w, hid_t object, const std::string& owner,
                                  const std::string& name);
std::vector<double> read_doubles_attribute(const Where& w, hid_t object, const std::string& owner,
                                           const std::string& name, std::size_t count);
/// Names of the object's attributes that are scalar floating-point values.
std::vector<std::string> scalar_double_attribute_names(const Where& w, hid_t object,
                                                       const std::string& owner);

// Datasets of fixed shape, contiguous. `file_type` is the on-disk type (little-endian IEEE or
// two's complement, fixed width, so files do not depend on the writing machine).
void write_dataset(const Where& w, hid_t file, const std::string& name, hid_t file_type,
                   hid_t memory_type, const std::vector<hsize_t>& dims, const void* data);

/// Reads a whole dataset; `expected` gives its rank and every fixed extent (-1: any).
template <class T>
std::vector<T> read_dataset(const Where& w, hid_t file, const std::string& name,
                            const std::vector<long long>& expected, std::vector<hsize_t>* dims);

/// The extents of a dataset.
std::vector<hsize_t> dataset_dims(const Where& w, hid_t file, const std::string& name);
/// Names of the datasets directly inside a group, in name order.
std::vector<std::string> dataset_names(const Where& w, hid_t group, const std::string& owner);

}  // namespace oedo::h5
