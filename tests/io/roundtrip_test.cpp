// What goes into an oedo file comes back out bit for bit: header, pins, snapshots (state and
// attributes), the steps table across appends, and files reopened or checkpointed for resume.
#include <cmath>
#include <limits>

#include "io_support.hpp"
#include "oedo/version.hpp"

namespace oedo::test {
namespace {

using RoundTrip = IoTest;

TEST_F(RoundTrip, SnapshotsReadBackBitExactly) {
  const auto path = file("run.h5");
  const State first = random_state(5, 7, 11);
  State second = random_state(5, 7, 11);  // same pins: a later configuration of the same run
  second.position[3] = Eigen::Vector3d(1.0 / 3.0, -2.5e-300, 1e300);
  second.orientation[2] = Eigen::Quaterniond(0.0, -0.0, 1.0, 0.0);
  second.bonds.remove_if_flagged({1, 0, 0, 0, 0});
  second.box.length = Eigen::Vector3d(11.0, 10.5, 9.25);
  second.box.periodic_z = true;
  second.has_walls = false;
  second.walls = {1.0 / 7.0, 2.0 / 7.0};
  second.slab = {1, 0, 0, -1, 1};

  OutputFile out = OutputFile::create(path, test_header(), first);
  out.write_snapshot(0, first, {});
  out.write_snapshot(1, second, {});
  EXPECT_EQ(out.snapshot_count(), 2);
  out.commit();

  EXPECT_EQ(snapshot_count(path), 2);
  expect_same_state(first, read_snapshot(path, 0));
  expect_same_state(second, read_snapshot(path, 1));
  expect_same_state(second, read_snapshot(path, -1));
  EXPECT_TRUE(read_snapshot(path, 0).slab.empty());
}

TEST_F(RoundTrip, HeaderKeepsSceneSeedAndUnits) {
  const auto path = file("run.h5");
  RunHeader header = test_header();
  // The largest seed would not survive a signed or a double store.
  header.seed = std::numeric_limits<std::uint64_t>::max();
  OutputFile out = OutputFile::create(path, header, random_state(3, 4, 1));
  out.commit();
  const RunHeader back = read_header(path);
  EXPECT_EQ(back.scene_toml, header.scene_toml);
  EXPECT_EQ(back.seed, header.seed);
  EXPECT_EQ(back.units, std::string(kUnitsText));
  EXPECT_EQ(back.oedo_version, std::string(kVersion));
  EXPECT_EQ(back.schema_version, kSchemaVersion);
  EXPECT_EQ(snapshot_count(path), 0);
  EXPECT_EQ(back.blas, "") << "a header without a BLAS writes none";
}

TEST_F(RoundTrip, HeaderKeepsTheBlasOfTheCreatingProcess) {
  const auto path = file("run.h5");
  RunHeader header = test_header();
  header.blas = "/usr/lib/x86_64-linux-gnu/openblas-serial/libblas.so.3, OpenBLAS Haswell kernels (set by OPENBLAS_CORETYPE)";
  OutputFile out = OutputFile::create(path, header, random_state(3, 4, 1));
  out.commit();
  EXPECT_EQ(read_header(path).blas, header.blas);
}

TEST_F(RoundTrip, SnapshotAttributesKeepEveryBit) {
  const auto path = file("run.h5");
  const double payload_nan = std::bit_cast<double>(std::uint64_t{0x7ff8000000000123});
  const std::map<std::string, double> attributes = {
      {"pressure", 0.012589254117941673},
      {"phi", 1.0 / 3.0},
      {"E_bonds", -0.0},
      {"tiny", 4.9406564584124654e-324},
      {"huge", std::numeric_limits<double>::infinity()},
      {"nan", payload_nan},
      {"pressure index", 3.0}};
  const State s = random_state(4, 5, 3);
  OutputFile out = OutputFile::create(path, test_header(), s);
  out.write_snapshot(0, s, {{"pressure", 1.0}});
  out.write_snapshot(1, s, attributes);
  out.commit();
  const auto back = read_snapshot_attributes(path, 1);
  ASSERT_EQ(back.size(), attributes.size()) << "state attributes (box, walls) must not leak in";
  for (const auto& [name, value] : attributes) {
    ASSERT_TRUE(back.count(name)) << name;
    EXPECT_EQ(bits(back.at(name)), bits(value)) << name;
  }
  EXPECT_EQ(read_snapshot_attributes(path, 0), (std::map<std::string, double>{{"pressure", 1.0}}));
  EXPECT_EQ(read_snapshot_attributes(path, -1).size(), attributes.size());
}

TEST_F(RoundTrip, NoBondsAndNoAggregateLabels) {
  const auto path = file("run.h5");
  State s = random_state(3, 2, 5);
  s.bonds = BondList(3, 2);
  s.aggregate.clear();
  OutputFile out = OutputFile::create(path, test_header(), s);
  out.write_snapshot(0, s, {});
  out.commit();
  const State back = read_snapshot(path, 0);
  EXPECT_EQ(back.bonds.size(), 0);
  EXPECT_EQ(back.aggregate, (std::vector<int>{-1, -1, -1}));  // documented: -1 = no label
  EXPECT_TRUE(back.bonds.pin_free(0, 0));
}

TEST_F(RoundTrip, StepsAppendAcrossCalls) {
  const auto path = file("run.h5");
  OutputFile out = OutputFile::create(path, test_header(), random_state(2, 3, 1));
  // More rows than one chunk (256), so the table grows across chunk boundaries.
  for (int r = 0; r < 300; ++r) {
    std::map<std::string, double> row = {{"P", 0.01 * std::pow(1.1, r)}, {"phi", r / 7.0}};
    if (r >= 100) row["late"] = r;   // a column that appears later
    if (r == 200) row.erase("phi");  // a row missing a known column
    out.append_step(row);
  }
  EXPECT_EQ(out.step_count(), 300);
  out.commit();
  const auto steps = read_steps(path);
  ASSERT_EQ(steps.size(), 3u);
  for (const auto& [name, column] : steps) EXPECT_EQ(column.size(), 300u) << name;
  for (int r = 0; r < 300; ++r) {
    EXPECT_EQ(bits(steps.at("P")[r]), bits(0.01 * std::pow(1.1, r))) << r;
    if (r == 200)
      EXPECT_TRUE(std::isnan(steps.at("phi")[r]));
    else
      EXPECT_EQ(bits(steps.at("phi")[r]), bits(r / 7.0)) << r;
    if (r < 100)
      EXPECT_TRUE(std::isnan(steps.at("late")[r])) << r;
    else
      EXPECT_EQ(steps.at("late")[r], r);
  }
}

TEST_F(RoundTrip, OpenExistingAppendsAndKeepsTheOriginalUntilCommit) {
  const auto path = file("run.h5");
  const State s = random_state(4, 5, 9);
  {
    OutputFile out = OutputFile::create(path, test_header(), s);
    out.write_snapshot(0, s, {{"P", 1.0}});
    out.append_step({{"P", 1.0}, {"phi", 0.1}});
    out.append_step({{"P", 2.0}, {"phi", 0.2}});
    out.commit();
  }
  State later = s;
  later.position[0].z() += 0.125;
  {
    OutputFile again = OutputFile::open_existing(path);
    EXPECT_EQ(again.snapshot_count(), 1);
    EXPECT_EQ(again.step_count(), 2);
    again.write_snapshot(1, later, {{"P", 3.0}});
    again.append_step({{"P", 3.0}, {"phi", 0.3}, {"iterations", 17.0}});
    EXPECT_EQ(snapshot_count(path), 1) << "the committed file changed before commit";
    again.commit();
  }
  EXPECT_EQ(entries(), (std::vector<std::string>{"run.h5"}));
  EXPECT_EQ(snapshot_count(path), 2);
  expect_same_state(s, read_snapshot(path, 0));
  expect_same_state(later, read_snapshot(path, 1));
  const auto steps = read_steps(path);
  EXPECT_EQ(steps.at("P"), (std::vector<double>{1.0, 2.0, 3.0}));
  EXPECT_EQ(steps.at("phi"), (std::vector<double>{0.1, 0.2, 0.3}));
  ASSERT_EQ(steps.at("iterations").size(), 3u);
  EXPECT_TRUE(std::isnan(steps.at("iterations")[0]));
  EXPECT_EQ(steps.at("iterations")[2], 17.0);
  EXPECT_EQ(read_header(path).scene_toml, test_header().scene_toml);
}

TEST_F(RoundTrip, AbandonedReopenLeavesTheOriginal) {
  const auto path = file("run.h5");
  const State s = random_state(3, 3, 2);
  {
    OutputFile out = OutputFile::create(path, test_header(), s);
    out.write_snapshot(0, s, {});
    out.commit();
  }
  {
    OutputFile again = OutputFile::open_existing(path);
    again.write_snapshot(1, s, {});
  }
  EXPECT_EQ(entries(), (std::vector<std::string>{"run.h5"}));
  EXPECT_EQ(snapshot_count(path), 1);
}

TEST_F(RoundTrip, CheckpointPublishesWhatIsWrittenAndGoesOn) {
  const auto path = file("run.h5");
  const State s = random_state(3, 3, 4);
  OutputFile out = OutputFile::create(path, test_header(), s);
  out.write_snapshot(0, s, {});
  out.append_step({{"P", 1.0}});
  out.checkpoint();
  EXPECT_EQ(snapshot_count(path), 1);
  EXPECT_EQ(read_steps(path).at("P").size(), 1u);
  out.write_snapshot(1, s, {});
  out.append_step({{"P", 2.0}});
  out.flush();
  EXPECT_EQ(snapshot_count(path), 1) << "only checkpoint() and commit() publish";
  out.checkpoint();
  EXPECT_EQ(snapshot_count(path), 2);
  out.write_snapshot(2, s, {});
  out.commit();
  EXPECT_EQ(snapshot_count(path), 3);
  EXPECT_EQ(read_steps(path).at("P"), (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(entries(), (std::vector<std::string>{"run.h5"}));
}

TEST_F(RoundTrip, MisuseIsRejected) {
  const auto path = file("run.h5");
  const State s = random_state(3, 3, 4);
  OutputFile out = OutputFile::create(path, test_header(), s);
  EXPECT_THROW(out.write_snapshot(1, s, {}), std::logic_error) << "gap in numbering";
  EXPECT_THROW(out.write_snapshot(0, random_state(4, 3, 1), {}), std::logic_error) << "wrong N";
  EXPECT_THROW(out.write_snapshot(0, random_state(3, 2, 1), {}), std::logic_error) << "wrong n_t";
  EXPECT_THROW(out.write_snapshot(0, s, {{"box", 1.0}}), std::invalid_argument);
  EXPECT_THROW(out.write_snapshot(0, s, {{"a/b", 1.0}}), std::invalid_argument);
  EXPECT_THROW(out.append_step({{"", 1.0}}), std::invalid_argument);
  EXPECT_EQ(out.snapshot_count(), 0) << "a rejected snapshot must not count";
  out.write_snapshot(0, s, {});
  EXPECT_THROW(out.write_snapshot(0, s, {}), std::logic_error) << "duplicate";
  out.commit();
  EXPECT_THROW(out.write_snapshot(1, s, {}), std::logic_error);
  EXPECT_THROW(out.commit(), std::logic_error);
  EXPECT_EQ(snapshot_count(path), 1);
}

}  // namespace
}  // namespace oedo::test
