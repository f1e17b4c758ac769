#pragma once
// The run's HDF5 output (layout: docs/output.md). A file appears at its path only whole: writing
// goes to "<path>.partial", and commit() or checkpoint() renames it into place atomically. Doubles
// round-trip bit for bit. Readers throw InputError naming the path and the missing or bad object.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "oedo/model/state.hpp"

namespace oedo {

/// What the root attribute `units` says, in every file oedo writes.
inline constexpr const char* kUnitsText =
    "length: 2a = 1 (a = 1/2); energy: E_o = k l_o^2/2 in reported columns; pressure: P/P_o; "
    "raw positions in units of 2a";

/// Run-wide metadata: the root attributes of the file.
struct RunHeader {
  std::string scene_toml;  ///< the full scene, as TOML text, enough to rerun or resume
  std::uint64_t seed = 0;
  std::string units = kUnitsText;
  /// The BLAS and its kernels of the process that created the file (blas_description), so that its
  /// timings say what they ran on; not written when empty, "" when read from a file without it.
  std::string blas;
  // Filled by read_header(); create() ignores them and writes this build's values.
  std::string oedo_version;
  int schema_version = 0;
};

class OutputFile {
 public:
  /// Starts "<path>.partial" (replacing a stale one) with the header and the pins of `state`.
  /// Nothing at `path` changes until commit() or checkpoint(). Throws std::runtime_error if the
  /// file cannot be created.
  static OutputFile create(const std::filesystem::path& path, const RunHeader& header,
                           const State& state);
  /// Reopens a committed file to append snapshots and steps (for --resume): copies it to
  /// "<path>.partial" and writes there; `path` keeps its old content until commit(). Throws
  /// InputError if `path` is not an oedo file of this build's schema_version.
  static OutputFile open_existing(const std::filesystem::path& path);

  OutputFile(OutputFile&&) noexcept;
  OutputFile& operator=(OutputFile&&) noexcept;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  /// An uncommitted file is discarded: the partial file is removed, `path` is untouched.
  ~OutputFile();

  /// Writes /snapshots/<k>. Snapshots are numbered 0, 1, 2, ... without gaps, so k must equal
  /// snapshot_count() (std::logic_error otherwise); put the pressure index in `attributes` if it
  /// differs. The state must have the file's N and n_t. Attribute names must be non-empty, free of
  /// '/', and not one of the state's own: box, periodic_z, has_walls, wall_bottom, wall_top.
  void write_snapshot(int k, const State& state, const std::map<std::string, double>& attributes);
  /// Appends one row to the table /steps: every column a 1-D float64 dataset, all of one length.
  /// A column first seen now reads NaN in earlier rows; a known column missing from `row` gets NaN.
  void append_step(const std::map<std::string, double>& row);
  /// Pushes buffered data to the partial file (it stays partial; see checkpoint()).
  void flush();
  /// Makes `path` hold everything written so far (atomically, as commit() does) and keeps the
  /// file open for more. A crashed run then leaves its last checkpoint at `path` for --resume.
  void checkpoint();
  /// Closes the file and renames it onto `path` (replacing any file there). Afterwards the
  /// object is spent: every other call throws std::logic_error.
  void commit();

  int snapshot_count() const;
  int step_count() const;
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  explicit OutputFile(std::unique_ptr<Impl> impl);
  Impl& live(const char* operation) const;
  std::unique_ptr<Impl> impl_;
};

// Readers (for `oedo info`, `oedo export`, --resume). Each opens the file read-only.
RunHeader read_header(const std::filesystem::path& path);
int snapshot_count(const std::filesystem::path& path);
/// Snapshot k (k = -1: the last), with pins, box, walls, bonds (BondList rebuilt), aggregate and,
/// if stored, slab membership.
State read_snapshot(const std::filesystem::path& path, int k);
/// The scalar attributes of snapshot k (k = -1: the last) other than the state's own.
std::map<std::string, double> read_snapshot_attributes(const std::filesystem::path& path, int k);
/// Every column of /steps.
std::map<std::string, std::vector<double>> read_steps(const std::filesystem::path& path);

}  // namespace oedo
