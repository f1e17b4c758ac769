#pragma once
// Private to src/io: the names of the oedo HDF5 layout (docs/output.md), shared by the writer and
// the readers so the two cannot drift apart, and the checks that make a file an oedo file.
#include <string>

#include "hdf5_util.hpp"

namespace oedo::layout {

inline constexpr const char* kRoot = "/";
inline constexpr const char* kPins = "/pins";
inline constexpr const char* kSnapshots = "/snapshots";
inline constexpr const char* kSteps = "/steps";
inline constexpr const char* kCount = "count";  ///< attribute of /snapshots
inline constexpr const char* kRows = "rows";    ///< attribute of /steps

inline std::string snapshot_group(int k) {
  return std::string(kSnapshots) + "/" + std::to_string(k);
}

/// Snapshot attributes that hold the state itself, not the caller's attributes map.
bool is_state_attribute(const std::string& name);
/// A usable HDF5 link or attribute name: non-empty, no '/', not ".".
bool valid_name(const std::string& name);

/// Opens an existing file read-only (or read-write) after checking it is an HDF5 file whose root
/// says schema_version <= kSchemaVersion; throws through `w` naming what is wrong.
h5::Handle open_oedo_file(const h5::Where& w, bool writable, int* schema_version);

struct Extents {
  int spheres = 0;
  int pins_per_sphere = 0;
};
/// N and n_t, from the shape of /pins.
Extents read_extents(const h5::Where& w, hid_t file);
int read_snapshot_count(const h5::Where& w, hid_t file);

}  // namespace oedo::layout
