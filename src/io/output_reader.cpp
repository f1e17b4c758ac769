// Readers of the oedo HDF5 layout and the checks that a file is one. Every shape, type and index
// is checked before use, so a damaged or foreign file fails with InputError naming the path and
// the object, never with a crash or a silently wrong State.
#include <cmath>
#include <algorithm>
#include <array>
#include <climits>

#include "layout.hpp"
#include "oedo/io/output_file.hpp"
#include "oedo/scene/errors.hpp"
#include "oedo/version.hpp"

namespace oedo {

namespace layout {

bool is_state_attribute(const std::string& name) {
  static constexpr std::array<const char*, 5> kNames = {"box", "periodic_z", "has_walls",
                                                        "wall_bottom", "wall_top"};
  return std::any_of(kNames.begin(), kNames.end(), [&](const char* n) { return name == n; });
}

bool valid_name(const std::string& name) {
  return !name.empty() && name != "." && name.find('/') == std::string::npos;
}

h5::Handle open_oedo_file(const h5::Where& w, bool writable, int* schema_version) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(w.path, ec)) w.fail("no such file");
  if (H5Fis_hdf5(w.path.c_str()) <= 0) w.fail("not an HDF5 file");
  h5::Handle fapl = h5::plist_handle(H5Pcreate(H5P_FILE_ACCESS));
  // Keep locking where the file system offers it, but do not fail where it does not (NFS).
  H5Pset_file_locking(fapl.get(), true, true);
  h5::Handle file = h5::file_handle(
      H5Fopen(w.path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl.get()));
  if (!file) w.fail_hdf5("cannot open the HDF5 file");
  h5::Handle root = h5::open_group(w, file.get(), kRoot);
  if (!h5::attribute_exists(root.get(), "schema_version"))
    w.fail("not an oedo output file (the root attribute schema_version is missing)");
  const long long schema = h5::read_int_attribute(w, root.get(), kRoot, "schema_version");
  if (schema < 1) w.fail("invalid schema_version " + std::to_string(schema));
  if (schema > kSchemaVersion) {
    std::string by;
    if (h5::attribute_exists(root.get(), "created_by"))
      by = " (" + h5::read_string_attribute(w, root.get(), kRoot, "created_by") + ")";
    w.fail("written with schema_version " + std::to_string(schema) + " by a newer oedo" + by +
           "; this build (oedo " + kVersion +
           ") reads schema_version <= " + std::to_string(kSchemaVersion));
  }
  if (schema_version != nullptr) *schema_version = static_cast<int>(schema);
  return file;
}

Extents read_extents(const h5::Where& w, hid_t file) {
  const std::vector<hsize_t> dims = h5::dataset_dims(w, file, kPins);
  if (dims.size() != 3 || dims[2] != 3 || dims[0] > INT_MAX || dims[1] > INT_MAX)
    w.fail("dataset /pins must have shape (N, n_t, 3)");
  return {static_cast<int>(dims[0]), static_cast<int>(dims[1])};
}

int read_snapshot_count(const h5::Where& w, hid_t file) {
  h5::Handle group = h5::open_group(w, file, kSnapshots);
  const long long count = h5::read_int_attribute(w, group.get(), kSnapshots, kCount);
  if (count < 0 || count > INT_MAX) w.fail("invalid snapshot count " + std::to_string(count));
  return static_cast<int>(count);
}

}  // namespace layout

namespace {

/// Maps k = -1 to the last snapshot and checks the index and that its group exists.
int resolve_snapshot(const h5::Where& w, hid_t file, int k) {
  const int count = layout::read_snapshot_count(w, file);
  if (k == -1) {
    if (count == 0) w.fail("holds no snapshots");
    k = count - 1;
  }
  if (k < 0 || k >= count)
    w.fail("has no snapshot " + std::to_string(k) + " (it holds " + std::to_string(count) +
           (count ? ", numbered 0 to " + std::to_string(count - 1) + ")" : ")"));
  if (!h5::link_exists(file, layout::snapshot_group(k)))
    w.fail("missing group " + layout::snapshot_group(k));
  return k;
}

std::vector<Eigen::Vector3d> to_vectors(const std::vector<double>& flat) {
  std::vector<Eigen::Vector3d> out(flat.size() / 3);
  for (std::size_t n = 0; n < out.size(); ++n)
    out[n] = Eigen::Vector3d(flat[3 * n], flat[3 * n + 1], flat[3 * n + 2]);
  return out;
}

/// Needs the state's positions and box: a file without `bond_image` gets the minimum image.
BondList read_bonds(const h5::Where& w, hid_t file, const std::string& group,
                    const layout::Extents& e, const State& state) {
  const std::string name = group + "/bonds";
  const std::vector<int> flat = h5::read_dataset<int>(w, file, name, {-1, 4}, nullptr);
  const long long rows = static_cast<long long>(flat.size() / 4);
  std::vector<int> images;
  if (h5::link_exists(file, group + "/bond_image"))
    images = h5::read_dataset<int>(w, file, group + "/bond_image", {rows, 3}, nullptr);
  BondList bonds(e.spheres, e.pins_per_sphere);
  for (std::size_t n = 0; n < flat.size() / 4; ++n) {
    Bond b{flat[4 * n], flat[4 * n + 1], flat[4 * n + 2], flat[4 * n + 3]};
    const auto sphere_ok = [&](int s) { return s >= 0 && s < e.spheres; };
    const auto pin_ok = [&](int p) { return p >= 0 && p < e.pins_per_sphere; };
    if (!sphere_ok(b.i) || !sphere_ok(b.j) || !pin_ok(b.p) || !pin_ok(b.q) || b.i == b.j ||
        !bonds.pin_free(b.i, b.p) || !bonds.pin_free(b.j, b.q))
      w.fail("row " + std::to_string(n) + " of " + name + " is not a valid bond (" +
             std::to_string(b.i) + ", " + std::to_string(b.p) + ", " + std::to_string(b.j) + ", " +
             std::to_string(b.q) + ")");
    if (!images.empty()) {
      b.image = {images[3 * n], images[3 * n + 1], images[3 * n + 2]};
    } else {
      b.image = state.box.image_of(state.position[b.j] - state.position[b.i]);
    }
    bonds.add(b);
  }
  return bonds;
}

}  // namespace

RunHeader read_header(const std::filesystem::path& path) {
  h5::ErrorSilencer quiet;
  const h5::Where w{path, true};
  RunHeader header;
  h5::Handle file = layout::open_oedo_file(w, false, &header.schema_version);
  h5::Handle root = h5::open_group(w, file.get(), layout::kRoot);
  header.scene_toml = h5::read_string_attribute(w, root.get(), layout::kRoot, "scene");
  header.seed = h5::read_u64_attribute(w, root.get(), layout::kRoot, "seed");
  header.units = h5::read_string_attribute(w, root.get(), layout::kRoot, "units");
  header.oedo_version = h5::read_string_attribute(w, root.get(), layout::kRoot, "oedo_version");
  if (h5::attribute_exists(root.get(), "blas"))  // files of session 20 on
    header.blas = h5::read_string_attribute(w, root.get(), layout::kRoot, "blas");
  return header;
}

int snapshot_count(const std::filesystem::path& path) {
  h5::ErrorSilencer quiet;
  const h5::Where w{path, true};
  h5::Handle file = layout::open_oedo_file(w, false, nullptr);
  return layout::read_snapshot_count(w, file.get());
}

State read_snapshot(const std::filesystem::path& path, int k) {
  h5::ErrorSilencer quiet;
  const h5::Where w{path, true};
  h5::Handle file = layout::open_oedo_file(w, false, nullptr);
  const hid_t f = file.get();
  const layout::Extents e = layout::read_extents(w, f);
  const long long n = e.spheres;
  const std::string group_name = layout::snapshot_group(resolve_snapshot(w, f, k));
  h5::Handle group = h5::open_group(w, f, group_name);

  State state;
  state.pins_per_sphere = e.pins_per_sphere;
  state.set_pins(to_vectors(h5::read_dataset<double>(w, f, layout::kPins, {n, e.pins_per_sphere, 3}, nullptr)));
  state.position =
      to_vectors(h5::read_dataset<double>(w, f, group_name + "/position", {n, 3}, nullptr));
  const std::vector<double> q =
      h5::read_dataset<double>(w, f, group_name + "/orientation", {n, 4}, nullptr);
  state.orientation.resize(static_cast<std::size_t>(n));
  for (std::size_t s = 0; s < state.orientation.size(); ++s)
    state.orientation[s] = Eigen::Quaterniond(q[4 * s], q[4 * s + 1], q[4 * s + 2], q[4 * s + 3]);
  state.aggregate = h5::read_dataset<int>(w, f, group_name + "/aggregate", {n}, nullptr);
  if (h5::link_exists(f, group_name + "/slab"))
    state.slab = h5::read_dataset<signed char>(w, f, group_name + "/slab", {n}, nullptr);

  const hid_t g = group.get();
  const std::vector<double> box = h5::read_doubles_attribute(w, g, group_name, "box", 3);
  state.box.length = Eigen::Vector3d(box[0], box[1], box[2]);
  state.box.periodic_z = h5::read_int_attribute(w, g, group_name, "periodic_z") != 0;
  state.bonds = read_bonds(w, f, group_name, e, state);
  state.has_walls = h5::read_int_attribute(w, g, group_name, "has_walls") != 0;
  state.walls.bottom = h5::read_double_attribute(w, g, group_name, "wall_bottom");
  state.walls.top = h5::read_double_attribute(w, g, group_name, "wall_top");
  return state;
}

std::map<std::string, double> read_snapshot_attributes(const std::filesystem::path& path, int k) {
  h5::ErrorSilencer quiet;
  const h5::Where w{path, true};
  h5::Handle file = layout::open_oedo_file(w, false, nullptr);
  const std::string group_name = layout::snapshot_group(resolve_snapshot(w, file.get(), k));
  h5::Handle group = h5::open_group(w, file.get(), group_name);
  std::map<std::string, double> attributes;
  for (const std::string& name : h5::scalar_double_attribute_names(w, group.get(), group_name))
    if (!layout::is_state_attribute(name))
      attributes[name] = h5::read_double_attribute(w, group.get(), group_name, name);
  return attributes;
}

std::map<std::string, std::vector<double>> read_steps(const std::filesystem::path& path) {
  h5::ErrorSilencer quiet;
  const h5::Where w{path, true};
  h5::Handle file = layout::open_oedo_file(w, false, nullptr);
  h5::Handle group = h5::open_group(w, file.get(), layout::kSteps);
  std::map<std::string, std::vector<double>> steps;
  for (const std::string& name : h5::dataset_names(w, group.get(), layout::kSteps))
    steps[name] = h5::read_dataset<double>(w, file.get(), std::string(layout::kSteps) + "/" + name,
                                           {-1}, nullptr);
  return steps;
}

}  // namespace oedo
