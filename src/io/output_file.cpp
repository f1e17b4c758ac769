// The writer of the oedo HDF5 layout. All writes go to "<path>.partial"; commit() and
// checkpoint() fsync it and rename a complete copy onto the path, so a reader (or a crash) never
// sees half a file there. An OutputFile destroyed before commit() removes its partial file.
#include "oedo/io/output_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "layout.hpp"
#include "oedo/version.hpp"

namespace oedo {

namespace fs = std::filesystem;

namespace {

constexpr hsize_t kStepsChunk = 256;

fs::path with_suffix(const fs::path& path, const char* suffix) {
  fs::path out = path;
  out += suffix;
  return out;
}

/// Flushes a closed file's data to the device: without it a rename can reach the disk before
/// the data, and a power cut would leave an empty or torn file at the path.
void sync_file(const h5::Where& w, const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) w.fail("cannot open " + path.string() + " to sync it");
  const int status = ::fsync(fd);
  ::close(fd);
  if (status != 0) w.fail("cannot sync " + path.string() + " to disk");
}

/// Makes a rename durable. Best effort: some file systems cannot sync a directory.
void sync_directory(const fs::path& file) {
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

h5::Handle access_plist() {
  h5::Handle fapl = h5::plist_handle(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_file_locking(fapl.get(), true, true);
  return fapl;
}

void check_name(const std::string& name, const char* what) {
  if (!layout::valid_name(name))
    throw std::invalid_argument(std::string("invalid ") + what + " name '" + name +
                                "' (must be non-empty, without '/', not '.')");
}

}  // namespace

struct OutputFile::Impl {
  fs::path path;
  fs::path partial;
  h5::Handle file;
  int spheres = 0;
  int pins_per_sphere = 0;
  int count = 0;  ///< snapshots written
  int rows = 0;   ///< rows of /steps
  std::set<std::string> columns;
  bool committed = false;

  h5::Where where() const { return {partial, false}; }

  ~Impl() {
    if (committed) return;
    h5::ErrorSilencer quiet;
    file.close();
    std::error_code ec;
    fs::remove(partial, ec);
  }

  void open_partial() {
    h5::Handle fapl = access_plist();
    file = h5::file_handle(H5Fopen(partial.c_str(), H5F_ACC_RDWR, fapl.get()));
    if (!file) where().fail_hdf5("cannot reopen the partial file");
  }

  void close_and_sync() {
    if (file.close() < 0) where().fail_hdf5("cannot close the file (data may be lost)");
    sync_file(where(), partial);
  }
};

OutputFile::OutputFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
OutputFile::OutputFile(OutputFile&&) noexcept = default;
OutputFile& OutputFile::operator=(OutputFile&&) noexcept = default;
OutputFile::~OutputFile() = default;

OutputFile::Impl& OutputFile::live(const char* operation) const {
  if (!impl_)
    throw std::logic_error(std::string("OutputFile::") + operation + " on a moved-from file");
  if (impl_->committed)
    throw std::logic_error(std::string("OutputFile::") + operation + " after commit() of " +
                           impl_->path.string());
  if (!impl_->file)
    throw std::logic_error(std::string("OutputFile::") + operation +
                           " on a file closed by an earlier failure: " + impl_->path.string());
  return *impl_;
}

OutputFile OutputFile::create(const fs::path& path, const RunHeader& header, const State& state) {
  const std::size_t n = state.position.size();
  const int n_t = state.pins_per_sphere;
  if (n_t < 0 || state.pins().size() != n * static_cast<std::size_t>(n_t))
    throw std::logic_error(
        "OutputFile::create: the state has " + std::to_string(state.pins().size()) +
        " pins, expected N * n_t = " + std::to_string(n) + " * " + std::to_string(n_t));
  h5::ErrorSilencer quiet;
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->partial = with_suffix(path, ".partial");
  impl->spheres = static_cast<int>(n);
  impl->pins_per_sphere = n_t;
  const h5::Where w = impl->where();

  h5::Handle fapl = access_plist();
  impl->file =
      h5::file_handle(H5Fcreate(impl->partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()));
  if (!impl->file) w.fail_hdf5("cannot create the output file");
  const hid_t f = impl->file.get();

  {
    h5::Handle root = h5::open_group(w, f, layout::kRoot);
    h5::write_attribute(w, root.get(), "oedo_version", std::string(kVersion));
    h5::write_attribute(w, root.get(), "schema_version", kSchemaVersion);
    h5::write_attribute(w, root.get(), "scene", header.scene_toml);
    h5::write_attribute(w, root.get(), "seed", header.seed);
    h5::write_attribute(w, root.get(), "units", header.units);
    h5::write_attribute(w, root.get(), "created_by", std::string("oedo ") + kVersion);
    if (!header.blas.empty()) h5::write_attribute(w, root.get(), "blas", header.blas);
  }
  std::vector<double> pins;
  pins.reserve(3 * state.pins().size());
  for (const Eigen::Vector3d& u : state.pins()) pins.insert(pins.end(), {u.x(), u.y(), u.z()});
  h5::write_dataset(w, f, layout::kPins, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                    {n, static_cast<hsize_t>(n_t), 3}, pins.data());
  {
    h5::Handle snapshots = h5::create_group(w, f, layout::kSnapshots);
    h5::write_attribute(w, snapshots.get(), layout::kCount, 0);
  }
  {
    h5::Handle steps = h5::create_group(w, f, layout::kSteps);
    h5::write_attribute(w, steps.get(), layout::kRows, 0);
  }
  return OutputFile(std::move(impl));
}

OutputFile OutputFile::open_existing(const fs::path& path) {
  h5::ErrorSilencer quiet;
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->partial = with_suffix(path, ".partial");
  {
    const h5::Where r{path, true};
    int schema = 0;
    h5::Handle file = layout::open_oedo_file(r, false, &schema);
    if (schema != kSchemaVersion)
      r.fail("has schema_version " + std::to_string(schema) + "; this build appends only to " +
             "schema_version " + std::to_string(kSchemaVersion));
    const layout::Extents e = layout::read_extents(r, file.get());
    impl->spheres = e.spheres;
    impl->pins_per_sphere = e.pins_per_sphere;
    impl->count = layout::read_snapshot_count(r, file.get());
    h5::Handle steps = h5::open_group(r, file.get(), layout::kSteps);
    const long long rows = h5::read_int_attribute(r, steps.get(), layout::kSteps, layout::kRows);
    impl->rows = static_cast<int>(rows);
    for (const std::string& name : h5::dataset_names(r, steps.get(), layout::kSteps)) {
      const std::vector<hsize_t> dims =
          h5::dataset_dims(r, file.get(), std::string(layout::kSteps) + "/" + name);
      if (dims.size() != 1 || dims[0] != static_cast<hsize_t>(rows))
        r.fail("column /steps/" + name + " does not have /steps rows = " + std::to_string(rows) +
               " entries");
      impl->columns.insert(name);
    }
  }
  std::error_code ec;
  fs::copy_file(path, impl->partial, fs::copy_options::overwrite_existing, ec);
  if (ec) impl->where().fail("cannot copy " + path.string() + ": " + ec.message());
  impl->open_partial();
  return OutputFile(std::move(impl));
}

void OutputFile::write_snapshot(int k, const State& state,
                                const std::map<std::string, double>& attributes) {
  Impl& impl = live("write_snapshot");
  if (k != impl.count)
    throw std::logic_error("OutputFile::write_snapshot: snapshot " + std::to_string(k) +
                           " out of order, the next is " + std::to_string(impl.count));
  const std::size_t n = static_cast<std::size_t>(impl.spheres);
  const auto sized = [n](std::size_t size, bool optional) {
    return size == n || (optional && size == 0);
  };
  if (!sized(state.position.size(), false) || !sized(state.orientation.size(), false) ||
      !sized(state.aggregate.size(), true) || !sized(state.slab.size(), true) ||
      state.pins_per_sphere != impl.pins_per_sphere)
    throw std::logic_error("OutputFile::write_snapshot: the state does not match the file's N = " +
                           std::to_string(n) + ", n_t = " + std::to_string(impl.pins_per_sphere));
  for (const auto& [name, value] : attributes) {
    check_name(name, "snapshot attribute");
    if (layout::is_state_attribute(name))
      throw std::invalid_argument("snapshot attribute name '" + name +
                                  "' is reserved for the state");
  }
  const int n_t = impl.pins_per_sphere;
  const int n_int = impl.spheres;
  for (const Bond& b : state.bonds.bonds())
    if (b.i < 0 || b.i >= n_int || b.j < 0 || b.j >= n_int || b.p < 0 || b.p >= n_t || b.q < 0 ||
        b.q >= n_t)
      throw std::logic_error("OutputFile::write_snapshot: bond out of range");

  h5::ErrorSilencer quiet;
  const h5::Where w = impl.where();
  const hid_t f = impl.file.get();
  const std::string name = layout::snapshot_group(k);
  h5::Handle group = h5::create_group(w, f, name);

  std::vector<double> flat;
  flat.reserve(4 * n);
  for (const Eigen::Vector3d& x : state.position) flat.insert(flat.end(), {x.x(), x.y(), x.z()});
  h5::write_dataset(w, f, name + "/position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3},
                    flat.data());
  flat.clear();
  for (const Eigen::Quaterniond& q : state.orientation)
    flat.insert(flat.end(), {q.w(), q.x(), q.y(), q.z()});
  h5::write_dataset(w, f, name + "/orientation", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 4},
                    flat.data());

  std::vector<int> bonds;
  bonds.reserve(4 * state.bonds.bonds().size());
  for (const Bond& b : state.bonds.bonds()) bonds.insert(bonds.end(), {b.i, b.p, b.j, b.q});
  h5::write_dataset(w, f, name + "/bonds", H5T_STD_I32LE, H5T_NATIVE_INT,
                    {state.bonds.bonds().size(), 4}, bonds.data());
  std::vector<int> images;
  images.reserve(3 * state.bonds.bonds().size());
  for (const Bond& b : state.bonds.bonds()) images.insert(images.end(), b.image.begin(), b.image.end());
  h5::write_dataset(w, f, name + "/bond_image", H5T_STD_I32LE, H5T_NATIVE_INT,
                    {state.bonds.bonds().size(), 3}, images.data());

  // Readers expect one aggregate label per sphere; a state without labels gets -1.
  const std::vector<int> aggregate =
      state.aggregate.empty() ? std::vector<int>(n, -1) : state.aggregate;
  h5::write_dataset(w, f, name + "/aggregate", H5T_STD_I32LE, H5T_NATIVE_INT, {n},
                    aggregate.data());
  if (!state.slab.empty())
    h5::write_dataset(w, f, name + "/slab", H5T_STD_I8LE, H5T_NATIVE_SCHAR, {n}, state.slab.data());

  const hid_t g = group.get();
  h5::write_attribute(
      w, g, "box",
      std::vector<double>{state.box.length.x(), state.box.length.y(), state.box.length.z()});
  h5::write_attribute(w, g, "periodic_z", state.box.periodic_z ? 1 : 0);
  h5::write_attribute(w, g, "has_walls", state.has_walls ? 1 : 0);
  h5::write_attribute(w, g, "wall_bottom", state.walls.bottom);
  h5::write_attribute(w, g, "wall_top", state.walls.top);
  for (const auto& [key, value] : attributes) h5::write_attribute(w, g, key, value);

  h5::Handle snapshots = h5::open_group(w, f, layout::kSnapshots);
  h5::write_attribute(w, snapshots.get(), layout::kCount, impl.count + 1);
  ++impl.count;
}

void OutputFile::append_step(const std::map<std::string, double>& row) {
  Impl& impl = live("append_step");
  for (const auto& [name, value] : row) check_name(name, "steps column");
  h5::ErrorSilencer quiet;
  const h5::Where w = impl.where();
  const hid_t f = impl.file.get();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const hsize_t rows = static_cast<hsize_t>(impl.rows);

  for (const auto& [name, value] : row) {
    if (impl.columns.count(name)) continue;
    // The NaN fill value is what earlier rows of a late column read as.
    h5::Handle dcpl = h5::plist_handle(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_chunk(dcpl.get(), 1, &kStepsChunk);
    H5Pset_fill_value(dcpl.get(), H5T_NATIVE_DOUBLE, &nan);
    const hsize_t unlimited = H5S_UNLIMITED;
    h5::Handle space = h5::dataspace_handle(H5Screate_simple(1, &rows, &unlimited));
    const std::string path = std::string(layout::kSteps) + "/" + name;
    h5::Handle dataset = h5::dataset_handle(H5Dcreate2(f, path.c_str(), H5T_IEEE_F64LE, space.get(),
                                                       H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
    if (!dataset) w.fail_hdf5("cannot create dataset " + path);
    impl.columns.insert(name);
  }

  const hsize_t grown = rows + 1;
  const hsize_t one = 1;
  h5::Handle memory = h5::dataspace_handle(H5Screate_simple(1, &one, nullptr));
  for (const std::string& name : impl.columns) {
    const std::string path = std::string(layout::kSteps) + "/" + name;
    h5::Handle dataset = h5::open_dataset(w, f, path);
    if (H5Dset_extent(dataset.get(), &grown) < 0) w.fail_hdf5("cannot extend " + path);
    h5::Handle space = h5::dataspace_handle(H5Dget_space(dataset.get()));
    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, &rows, nullptr, &one, nullptr);
    const auto found = row.find(name);
    const double value = found == row.end() ? nan : found->second;
    const herr_t status =
        H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT, &value);
    if (status < 0) w.fail_hdf5("cannot write " + path);
  }
  h5::Handle steps = h5::open_group(w, f, layout::kSteps);
  h5::write_attribute(w, steps.get(), layout::kRows, impl.rows + 1);
  ++impl.rows;
}

void OutputFile::flush() {
  Impl& impl = live("flush");
  h5::ErrorSilencer quiet;
  if (H5Fflush(impl.file.get(), H5F_SCOPE_GLOBAL) < 0) impl.where().fail_hdf5("cannot flush");
}

void OutputFile::checkpoint() {
  Impl& impl = live("checkpoint");
  h5::ErrorSilencer quiet;
  impl.close_and_sync();
  // Copy, then rename the copy: the path goes in one step from the old checkpoint to the new.
  const fs::path copy = with_suffix(impl.path, ".checkpoint");
  std::string error;
  try {
    std::error_code ec;
    fs::copy_file(impl.partial, copy, fs::copy_options::overwrite_existing, ec);
    if (ec) throw std::runtime_error("cannot copy to " + copy.string() + ": " + ec.message());
    sync_file(impl.where(), copy);
    fs::rename(copy, impl.path, ec);
    if (ec)
      throw std::runtime_error("cannot rename onto " + impl.path.string() + ": " + ec.message());
  } catch (const std::exception& e) {
    error = e.what();
    std::error_code ignored;
    fs::remove(copy, ignored);
  }
  impl.open_partial();  // a failed checkpoint must not end the run's ability to write
  if (!error.empty())
    throw std::runtime_error("checkpoint of " + impl.path.string() + ": " + error);
  sync_directory(impl.path);
}

void OutputFile::commit() {
  Impl& impl = live("commit");
  h5::ErrorSilencer quiet;
  impl.close_and_sync();
  std::error_code ec;
  fs::rename(impl.partial, impl.path, ec);
  if (ec) impl.where().fail("cannot rename onto " + impl.path.string() + ": " + ec.message());
  impl.committed = true;
  sync_directory(impl.path);
}

int OutputFile::snapshot_count() const { return live("snapshot_count").count; }
int OutputFile::step_count() const { return live("step_count").rows; }
const fs::path& OutputFile::path() const {
  if (!impl_) throw std::logic_error("OutputFile::path on a moved-from file");
  return impl_->path;
}

}  // namespace oedo
