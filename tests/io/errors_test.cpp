// Readers reject what is not an oedo file they can read, with InputError naming the path and the
// missing or bad part: no file, not HDF5, HDF5 without oedo's attributes, a newer schema, a
// missing group or dataset, a snapshot index out of range, and bonds that cannot be rebuilt.
#include <fstream>

#include "io_support.hpp"
#include "oedo/io/hdf5_handle.hpp"
#include "oedo/version.hpp"

namespace oedo::test {
namespace {

using ReadErrors = IoTest;

/// A committed two-snapshot file to damage.
std::filesystem::path good_file(const std::filesystem::path& path) {
  const State s = random_state(4, 5, 8);
  OutputFile out = OutputFile::create(path, test_header(), s);
  out.write_snapshot(0, s, {});
  out.write_snapshot(1, s, {});
  out.append_step({{"P", 1.0}});
  out.commit();
  return path;
}

/// Opens the file read-write with the raw C API for a test to break something.
h5::Handle open_raw(const std::filesystem::path& path) {
  h5::Handle f = h5::file_handle(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT));
  EXPECT_TRUE(f.valid());
  return f;
}

void set_root_int(const std::filesystem::path& path, const char* name, int value) {
  h5::Handle f = open_raw(path);
  h5::Handle root = h5::group_handle(H5Gopen2(f.get(), "/", H5P_DEFAULT));
  h5::Handle attribute = h5::attribute_handle(H5Aopen(root.get(), name, H5P_DEFAULT));
  ASSERT_GE(H5Awrite(attribute.get(), H5T_NATIVE_INT, &value), 0);
}

TEST_F(ReadErrors, MissingFileNamesThePath) {
  const auto path = file("absent.h5");
  expect_input_error([&] { read_header(path); }, {path.string(), "no such file"});
  expect_input_error([&] { OutputFile::open_existing(path); }, {path.string()});
}

TEST_F(ReadErrors, NonHdf5FileNamesThePath) {
  const auto path = file("scene.toml");
  { std::ofstream(path) << "seed = 1\n"; }
  expect_input_error([&] { read_snapshot(path, 0); }, {path.string(), "not an HDF5 file"});
  expect_input_error([&] { read_steps(path); }, {path.string(), "not an HDF5 file"});
}

TEST_F(ReadErrors, ForeignHdf5FileIsNotAnOedoFile) {
  const auto path = file("foreign.h5");
  {
    h5::Handle f =
        h5::file_handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    ASSERT_TRUE(f.valid());
  }
  expect_input_error([&] { snapshot_count(path); }, {path.string(), "not an oedo output file"});
}

TEST_F(ReadErrors, NewerSchemaIsRefused) {
  const auto path = good_file(file("run.h5"));
  set_root_int(path, "schema_version", kSchemaVersion + 1);
  const std::string newer = "schema_version " + std::to_string(kSchemaVersion + 1);
  expect_input_error([&] { read_header(path); }, {path.string(), newer, "newer"});
  expect_input_error([&] { read_snapshot(path, 0); }, {path.string(), newer});
  expect_input_error([&] { OutputFile::open_existing(path); }, {path.string(), newer});
  EXPECT_FALSE(std::filesystem::exists(file("run.h5.partial")));
}

TEST_F(ReadErrors, MissingSnapshotGroupIsNamed) {
  const auto path = good_file(file("run.h5"));
  {
    h5::Handle f = open_raw(path);
    ASSERT_GE(H5Ldelete(f.get(), "/snapshots/1", H5P_DEFAULT), 0);
  }
  expect_input_error([&] { read_snapshot(path, 1); },
                     {path.string(), "missing group /snapshots/1"});
  expect_input_error([&] { read_snapshot_attributes(path, -1); }, {path.string(), "/snapshots/1"});
  EXPECT_NO_THROW(read_snapshot(path, 0));
}

TEST_F(ReadErrors, MissingDatasetsAndGroupsAreNamed) {
  const auto path = good_file(file("run.h5"));
  {
    h5::Handle f = open_raw(path);
    ASSERT_GE(H5Ldelete(f.get(), "/snapshots/0/orientation", H5P_DEFAULT), 0);
    ASSERT_GE(H5Ldelete(f.get(), "/steps", H5P_DEFAULT), 0);
  }
  expect_input_error([&] { read_snapshot(path, 0); },
                     {path.string(), "missing dataset /snapshots/0/orientation"});
  expect_input_error([&] { read_steps(path); }, {path.string(), "missing group /steps"});
  {
    h5::Handle f = open_raw(path);
    ASSERT_GE(H5Ldelete(f.get(), "/snapshots", H5P_DEFAULT), 0);
  }
  expect_input_error([&] { snapshot_count(path); }, {path.string(), "missing group /snapshots"});
}

TEST_F(ReadErrors, SnapshotIndexOutOfRange) {
  const auto path = good_file(file("run.h5"));
  expect_input_error([&] { read_snapshot(path, 2); }, {path.string(), "no snapshot 2", "0 to 1"});
  expect_input_error([&] { read_snapshot(path, -2); }, {path.string(), "no snapshot -2"});
  const auto empty = file("empty.h5");
  OutputFile::create(empty, test_header(), random_state(2, 2, 1)).commit();
  expect_input_error([&] { read_snapshot(empty, -1); }, {empty.string(), "no snapshots"});
}

TEST_F(ReadErrors, BondsThatCannotBeRebuiltAreRefused) {
  const auto path = good_file(file("run.h5"));
  {
    h5::Handle f = open_raw(path);
    h5::Handle bonds = h5::dataset_handle(H5Dopen2(f.get(), "/snapshots/0/bonds", H5P_DEFAULT));
    // Row 1 takes over row 0's first pin: one pin with two bonds.
    std::vector<int> rows(4 * 4);
    ASSERT_GE(H5Dread(bonds.get(), H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), 0);
    rows[4] = rows[0];
    rows[5] = rows[1];
    ASSERT_GE(H5Dwrite(bonds.get(), H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), 0);
  }
  expect_input_error([&] { read_snapshot(path, 0); },
                     {path.string(), "row 1 of /snapshots/0/bonds"});
  EXPECT_NO_THROW(read_snapshot(path, 1));
}

TEST_F(ReadErrors, WrongShapeIsReported) {
  const auto path = good_file(file("run.h5"));
  {
    h5::Handle f = open_raw(path);
    ASSERT_GE(H5Ldelete(f.get(), "/snapshots/1/position", H5P_DEFAULT), 0);
    const hsize_t dims[2] = {3, 3};
    h5::Handle space = h5::dataspace_handle(H5Screate_simple(2, dims, nullptr));
    h5::Handle d =
        h5::dataset_handle(H5Dcreate2(f.get(), "/snapshots/1/position", H5T_IEEE_F64LE, space.get(),
                                      H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    ASSERT_TRUE(d.valid());
  }
  expect_input_error([&] { read_snapshot(path, 1); },
                     {path.string(), "/snapshots/1/position has shape (3, 3), expected (4, 3)"});
}

}  // namespace
}  // namespace oedo::test
