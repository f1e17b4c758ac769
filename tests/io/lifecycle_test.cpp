// A file exists at its path only once committed: an abandoned OutputFile leaves neither the path
// nor its partial file, an old file at the path survives until the new one commits, and a moved
// OutputFile keeps exactly one owner of the partial file.
#include <fstream>

#include "io_support.hpp"

namespace oedo::test {
namespace {

using Lifecycle = IoTest;

TEST_F(Lifecycle, UncommittedLeavesNoFileAndNoPartial) {
  const auto path = file("run.h5");
  const State s = random_state(3, 4, 1);
  {
    OutputFile out = OutputFile::create(path, test_header(), s);
    out.write_snapshot(0, s, {});
    out.append_step({{"P", 1.0}});
    out.flush();
    EXPECT_TRUE(std::filesystem::exists(file("run.h5.partial")));
    EXPECT_FALSE(std::filesystem::exists(path)) << "visible before commit";
  }
  EXPECT_TRUE(entries().empty()) << "left behind: " << (entries().empty() ? "" : entries()[0]);
}

TEST_F(Lifecycle, UncommittedRunLeavesTheOldFileAlone) {
  const auto path = file("run.h5");
  { std::ofstream(path) << "old results"; }
  {
    OutputFile out = OutputFile::create(path, test_header(), random_state(3, 4, 1));
    out.append_step({{"P", 1.0}});
  }
  EXPECT_EQ(entries(), (std::vector<std::string>{"run.h5"}));
  std::ifstream in(path);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "old results");
}

TEST_F(Lifecycle, CommitReplacesTheOldFileAndRemovesThePartial) {
  const auto path = file("run.h5");
  { std::ofstream(path) << "old results"; }
  const State s = random_state(3, 4, 1);
  OutputFile out = OutputFile::create(path, test_header(), s);
  out.write_snapshot(0, s, {});
  out.commit();
  EXPECT_EQ(entries(), (std::vector<std::string>{"run.h5"}));
  EXPECT_EQ(snapshot_count(path), 1);
}

TEST_F(Lifecycle, StalePartialFromACrashIsReplaced) {
  const auto path = file("run.h5");
  { std::ofstream(file("run.h5.partial")) << "debris of a killed run"; }
  const State s = random_state(2, 2, 1);
  OutputFile out = OutputFile::create(path, test_header(), s);
  out.write_snapshot(0, s, {});
  out.commit();
  EXPECT_EQ(entries(), (std::vector<std::string>{"run.h5"}));
  EXPECT_EQ(snapshot_count(path), 1);
}

TEST_F(Lifecycle, MovedFileHasOneOwner) {
  const auto path = file("run.h5");
  const State s = random_state(3, 4, 1);
  OutputFile target = OutputFile::create(file("other.h5"), test_header(), s);
  {
    OutputFile first = OutputFile::create(path, test_header(), s);
    first.write_snapshot(0, s, {});
    OutputFile second(std::move(first));
    EXPECT_THROW(first.commit(), std::logic_error);  // NOLINT(bugprone-use-after-move)
    target = std::move(second);  // discards other.h5.partial, takes over run.h5.partial
  }
  EXPECT_EQ(entries(), (std::vector<std::string>{"run.h5.partial"}));
  target.commit();
  EXPECT_EQ(entries(), (std::vector<std::string>{"run.h5"}));
  EXPECT_EQ(snapshot_count(path), 1);
}

TEST_F(Lifecycle, CreateInMissingDirectoryFails) {
  EXPECT_THROW(OutputFile::create(file("no/such/dir/run.h5"), test_header(), random_state(2, 2, 1)),
               std::runtime_error);
}

}  // namespace
}  // namespace oedo::test
