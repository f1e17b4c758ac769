// Typed HDF5 attribute and dataset access for the oedo layout (see hdf5_util.hpp). Readers check
// rank, extents and type class before reading, so a foreign or damaged file produces a message
// naming the object instead of garbage values.
#include "hdf5_util.hpp"

#include <stdexcept>

#include "oedo/scene/errors.hpp"

namespace oedo::h5 {

void Where::fail(const std::string& what) const {
  const std::string message = path.string() + ": " + what;
  if (reading) throw InputError(message);
  throw std::runtime_error(message);
}

void Where::fail_hdf5(const std::string& what) const {
  const std::string detail = error_text();
  fail(detail.empty() ? what : what + " (HDF5: " + detail + ")");
}

namespace {

std::string dims_text(const std::vector<hsize_t>& dims) {
  std::string text = "(";
  for (std::size_t n = 0; n < dims.size(); ++n) text += (n ? ", " : "") + std::to_string(dims[n]);
  return text + (dims.size() == 1 ? ",)" : ")");
}

Handle scalar_space() { return dataspace_handle(H5Screate(H5S_SCALAR)); }

Handle utf8_string_type() {
  Handle type = datatype_handle(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

void write_attribute_raw(const Where& w, hid_t object, const std::string& name, hid_t file_type,
                         hid_t memory_type, hid_t space, const void* data) {
  if (attribute_exists(object, name) && H5Adelete(object, name.c_str()) < 0)
    w.fail_hdf5("cannot replace attribute " + name);
  Handle attribute = attribute_handle(
      H5Acreate2(object, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT));
  if (!attribute) w.fail_hdf5("cannot create attribute " + name);
  if (H5Awrite(attribute.get(), memory_type, data) < 0)
    w.fail_hdf5("cannot write attribute " + name);
}

/// Opens an attribute and checks it holds `count` elements (0: a scalar) of the given class.
Handle open_attribute(const Where& w, hid_t object, const std::string& owner,
                      const std::string& name, H5T_class_t type_class, hssize_t count) {
  if (!attribute_exists(object, name)) w.fail("missing attribute '" + name + "' on " + owner);
  Handle attribute = attribute_handle(H5Aopen(object, name.c_str(), H5P_DEFAULT));
  if (!attribute) w.fail_hdf5("cannot open attribute '" + name + "' on " + owner);
  Handle type = datatype_handle(H5Aget_type(attribute.get()));
  Handle space = dataspace_handle(H5Aget_space(attribute.get()));
  const bool scalar = H5Sget_simple_extent_type(space.get()) == H5S_SCALAR;
  const hssize_t points = H5Sget_simple_extent_npoints(space.get());
  const bool shape_ok = count == 0 ? scalar : (!scalar && points == count);
  if (H5Tget_class(type.get()) != type_class || !shape_ok)
    w.fail("attribute '" + name + "' on " + owner + " has the wrong type or size");
  return attribute;
}

}  // namespace

bool link_exists(hid_t file, const std::string& name) {
  std::size_t end = 0;
  while (end != std::string::npos) {
    end = name.find('/', end + 1);
    const std::string prefix = name.substr(0, end);
    if (prefix.empty() || prefix == "/") continue;
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

bool attribute_exists(hid_t object, const std::string& name) {
  return H5Aexists(object, name.c_str()) > 0;
}

Handle create_group(const Where& w, hid_t file, const std::string& name) {
  Handle group =
      group_handle(H5Gcreate2(file, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!group) w.fail_hdf5("cannot create group " + name);
  return group;
}

Handle open_group(const Where& w, hid_t file, const std::string& name) {
  if (!link_exists(file, name)) w.fail("missing group " + name);
  Handle group = group_handle(H5Gopen2(file, name.c_str(), H5P_DEFAULT));
  if (!group) w.fail_hdf5(name + " is not a group");
  return group;
}

Handle open_dataset(const Where& w, hid_t file, const std::string& name) {
  if (!link_exists(file, name)) w.fail("missing dataset " + name);
  Handle dataset = dataset_handle(H5Dopen2(file, name.c_str(), H5P_DEFAULT));
  if (!dataset) w.fail_hdf5(name + " is not a dataset");
  return dataset;
}

void write_attribute(const Where& w, hid_t object, const std::string& name, double value) {
  Handle space = scalar_space();
  write_attribute_raw(w, object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, space.get(), &value);
}

void write_attribute(const Where& w, hid_t object, const std::string& name, int value) {
  Handle space = scalar_space();
  write_attribute_raw(w, object, name, H5T_STD_I32LE, H5T_NATIVE_INT, space.get(), &value);
}

void write_attribute(const Where& w, hid_t object, const std::string& name, std::uint64_t value) {
  Handle space = scalar_space();
  write_attribute_raw(w, object, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, space.get(), &value);
}

void write_attribute(const Where& w, hid_t object, const std::string& name,
                     const std::string& value) {
  Handle space = scalar_space();
  Handle type = utf8_string_type();
  const char* text = value.c_str();
  write_attribute_raw(w, object, name, type.get(), type.get(), space.get(), &text);
}

void write_attribute(const Where& w, hid_t object, const std::string& name,
                     const std::vector<double>& values) {
  const hsize_t n = values.size();
  Handle space = dataspace_handle(H5Screate_simple(1, &n, nullptr));
  write_attribute_raw(w, object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, space.get(),
                      values.data());
}

double read_double_attribute(const Where& w, hid_t object, const std::string& owner,
                             const std::string& name) {
  Handle attribute = open_attribute(w, object, owner, name, H5T_FLOAT, 0);
  double value = 0.0;
  if (H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value) < 0)
    w.fail_hdf5("cannot read attribute '" + name + "' on " + owner);
  return value;
}

long long read_int_attribute(const Where& w, hid_t object, const std::string& owner,
                             const std::string& name) {
  Handle attribute = open_attribute(w, object, owner, name, H5T_INTEGER, 0);
  long long value = 0;
  if (H5Aread(attribute.get(), H5T_NATIVE_LLONG, &value) < 0)
    w.fail_hdf5("cannot read attribute '" + name + "' on " + owner);
  return value;
}

std::uint64_t read_u64_attribute(const Where& w, hid_t object, const std::string& owner,
                                 const std::string& name) {
  Handle attribute = open_attribute(w, object, owner, name, H5T_INTEGER, 0);
  std::uint64_t value = 0;
  if (H5Aread(attribute.get(), H5T_NATIVE_UINT64, &value) < 0)
    w.fail_hdf5("cannot read attribute '" + name + "' on " + owner);
  return value;
}

std::string read_string_attribute(const Where& w, hid_t object, const std::string& owner,
                                  const std::string& name) {
  Handle attribute = open_attribute(w, object, owner, name, H5T_STRING, 0);
  Handle stored = datatype_handle(H5Aget_type(attribute.get()));
  if (H5Tis_variable_str(stored.get()) > 0) {
    Handle type = utf8_string_type();
    char* text = nullptr;
    if (H5Aread(attribute.get(), type.get(), &text) < 0)
      w.fail_hdf5("cannot read attribute '" + name + "' on " + owner);
    std::string value = text != nullptr ? text : "";
    Handle space = scalar_space();
    H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, &text);
    return value;
  }
  // Fixed-length strings (as other tools may write them) are read whole, then cut at the first NUL.
  const std::size_t size = H5Tget_size(stored.get());
  std::string buffer(size, '\0');
  Handle type = datatype_handle(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), size);
  if (H5Aread(attribute.get(), type.get(), buffer.data()) < 0)
    w.fail_hdf5("cannot read attribute '" + name + "' on " + owner);
  return buffer.substr(0, buffer.find('\0'));
}

std::vector<double> read_doubles_attribute(const Where& w, hid_t object, const std::string& owner,
                                           const std::string& name, std::size_t count) {
  Handle attribute =
      open_attribute(w, object, owner, name, H5T_FLOAT, static_cast<hssize_t>(count));
  std::vector<double> values(count);
  if (H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, values.data()) < 0)
    w.fail_hdf5("cannot read attribute '" + name + "' on " + owner);
  return values;
}

std::vector<std::string> scalar_double_attribute_names(const Where& w, hid_t object,
                                                       const std::string& owner) {
  H5O_info_t info;
  if (H5Oget_info2(object, &info, H5O_INFO_NUM_ATTRS) < 0)
    w.fail_hdf5("cannot list the attributes of " + owner);
  std::vector<std::string> names;
  for (hsize_t n = 0; n < info.num_attrs; ++n) {
    Handle attribute = attribute_handle(
        H5Aopen_by_idx(object, ".", H5_INDEX_NAME, H5_ITER_INC, n, H5P_DEFAULT, H5P_DEFAULT));
    if (!attribute) w.fail_hdf5("cannot open an attribute of " + owner);
    const ssize_t length = H5Aget_name(attribute.get(), 0, nullptr);
    std::string name(static_cast<std::size_t>(length), '\0');
    H5Aget_name(attribute.get(), name.size() + 1, name.data());
    Handle type = datatype_handle(H5Aget_type(attribute.get()));
    Handle space = dataspace_handle(H5Aget_space(attribute.get()));
    if (H5Tget_class(type.get()) == H5T_FLOAT &&
        H5Sget_simple_extent_type(space.get()) == H5S_SCALAR)
      names.push_back(std::move(name));
  }
  return names;
}

void write_dataset(const Where& w, hid_t file, const std::string& name, hid_t file_type,
                   hid_t memory_type, const std::vector<hsize_t>& dims, const void* data) {
  Handle space =
      dataspace_handle(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  Handle dataset = dataset_handle(H5Dcreate2(file, name.c_str(), file_type, space.get(),
                                             H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  if (!dataset) w.fail_hdf5("cannot create dataset " + name);
  if (H5Sget_simple_extent_npoints(space.get()) == 0) return;  // nothing to write, (0, 4) bonds
  if (H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    w.fail_hdf5("cannot write dataset " + name);
}

std::vector<hsize_t> dataset_dims(const Where& w, hid_t file, const std::string& name) {
  Handle dataset = open_dataset(w, file, name);
  Handle space = dataspace_handle(H5Dget_space(dataset.get()));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) w.fail_hdf5("cannot read the shape of " + name);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

namespace {
template <class T>
struct MemoryType;
template <>
struct MemoryType<double> {
  static hid_t get() { return H5T_NATIVE_DOUBLE; }
  static constexpr H5T_class_t type_class = H5T_FLOAT;
};
template <>
struct MemoryType<int> {
  static hid_t get() { return H5T_NATIVE_INT; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};
template <>
struct MemoryType<signed char> {
  static hid_t get() { return H5T_NATIVE_SCHAR; }
  static constexpr H5T_class_t type_class = H5T_INTEGER;
};
}  // namespace

template <class T>
std::vector<T> read_dataset(const Where& w, hid_t file, const std::string& name,
                            const std::vector<long long>& expected, std::vector<hsize_t>* dims) {
  const std::vector<hsize_t> shape = dataset_dims(w, file, name);
  bool shape_ok = shape.size() == expected.size();
  for (std::size_t n = 0; shape_ok && n < shape.size(); ++n)
    shape_ok = expected[n] < 0 || shape[n] == static_cast<hsize_t>(expected[n]);
  if (!shape_ok) {
    std::string want = "(";
    for (std::size_t n = 0; n < expected.size(); ++n)
      want +=
          (n ? ", " : "") + (expected[n] < 0 ? std::string("any") : std::to_string(expected[n]));
    w.fail("dataset " + name + " has shape " + dims_text(shape) + ", expected " + want +
           (expected.size() == 1 ? ",)" : ")"));
  }
  Handle dataset = open_dataset(w, file, name);
  Handle type = datatype_handle(H5Dget_type(dataset.get()));
  if (H5Tget_class(type.get()) != MemoryType<T>::type_class)
    w.fail("dataset " + name + " has the wrong element type");
  std::size_t count = 1;
  for (hsize_t d : shape) count *= static_cast<std::size_t>(d);
  std::vector<T> values(count);
  if (count > 0 && H5Dread(dataset.get(), MemoryType<T>::get(), H5S_ALL, H5S_ALL, H5P_DEFAULT,
                           values.data()) < 0)
    w.fail_hdf5("cannot read dataset " + name);
  if (dims != nullptr) *dims = shape;
  return values;
}

template std::vector<double> read_dataset<double>(const Where&, hid_t, const std::string&,
                                                  const std::vector<long long>&,
                                                  std::vector<hsize_t>*);
template std::vector<int> read_dataset<int>(const Where&, hid_t, const std::string&,
                                            const std::vector<long long>&, std::vector<hsize_t>*);
template std::vector<signed char> read_dataset<signed char>(const Where&, hid_t, const std::string&,
                                                            const std::vector<long long>&,
                                                            std::vector<hsize_t>*);

std::vector<std::string> dataset_names(const Where& w, hid_t group, const std::string& owner) {
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) w.fail_hdf5("cannot list " + owner);
  std::vector<std::string> names;
  for (hsize_t n = 0; n < info.nlinks; ++n) {
    const ssize_t length =
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, n, nullptr, 0, H5P_DEFAULT);
    if (length < 0) w.fail_hdf5("cannot list " + owner);
    std::string name(static_cast<std::size_t>(length), '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, n, name.data(), name.size() + 1,
                       H5P_DEFAULT);
    H5O_info_t object;
    if (H5Oget_info_by_name2(group, name.c_str(), &object, H5O_INFO_BASIC, H5P_DEFAULT) >= 0 &&
        object.type == H5O_TYPE_DATASET)
      names.push_back(std::move(name));
  }
  return names;
}

}  // namespace oedo::h5
