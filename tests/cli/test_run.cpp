// `oedo run` end to end: a run stopped after step k and resumed equals the uninterrupted run bit
// for bit (timing columns aside), and the same scene and seed give the same file content.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include "oedo/io/output_file.hpp"

namespace oedo {
namespace {

namespace fs = std::filesystem;

int oedo(const std::string& args) {
  const int raw = std::system((std::string(OEDO_BINARY) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

// A small breakable sediment: two aggregates of 8, a short protocol that breaks and makes bonds.
const std::string kScene =
    "--set system.N=16 --set initial.N_a=8 --set system.n_t=60 --set bonds.fragility=1 "
    "--set pressure.P_1=0.1 --set pressure.ratio=2 --set pressure.P_max=3";

void expect_same_results(const fs::path& a, const fs::path& b) {
  auto sa = read_steps(a), sb = read_steps(b);
  ASSERT_EQ(sa.size(), sb.size());
  for (const auto& [name, column] : sa) {
    if (name == "wall_seconds" || name == "cpu_seconds") continue;
    ASSERT_EQ(column.size(), sb[name].size()) << name;
    for (std::size_t i = 0; i < column.size(); ++i)
      EXPECT_EQ(std::memcmp(&column[i], &sb[name][i], sizeof(double)), 0) << name << " row " << i;
  }
  ASSERT_EQ(snapshot_count(a), snapshot_count(b));
  const State x = read_snapshot(a, -1), y = read_snapshot(b, -1);
  ASSERT_EQ(x.size(), y.size());
  for (int i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x.position[i], y.position[i]) << "sphere " << i;
    EXPECT_EQ(x.orientation[i].coeffs(), y.orientation[i].coeffs()) << "sphere " << i;
  }
  EXPECT_EQ(x.bonds.bonds(), y.bonds.bonds());
  EXPECT_EQ(x.walls.bottom, y.walls.bottom);
  EXPECT_EQ(x.walls.top, y.walls.top);
}

class Run : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("oedo_run_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(Run, ResumedRunEqualsUninterruptedRun) {
  const fs::path whole = dir_ / "whole.h5", split = dir_ / "split.h5";
  ASSERT_EQ(oedo("run " + kScene + " -o " + whole.string()), 0);
  ASSERT_EQ(oedo("run " + kScene + " --stop-after 2 -o " + split.string()), 0);
  EXPECT_EQ(read_steps(split).at("pressure").size(), 2u);
  ASSERT_EQ(oedo("run --resume " + split.string() + " --stop-after 1"), 0);
  EXPECT_EQ(read_steps(split).at("pressure").size(), 3u);
  ASSERT_EQ(oedo("run --resume " + split.string()), 0);
  expect_same_results(whole, split);
  EXPECT_FALSE(fs::exists(split.string() + ".partial"));
}

TEST_F(Run, SameSceneAndSeedGiveSameResults) {
  const fs::path a = dir_ / "a.h5", b = dir_ / "b.h5";
  ASSERT_EQ(oedo("run " + kScene + " -o " + a.string()), 0);
  ASSERT_EQ(oedo("run " + kScene + " -o " + b.string()), 0);
  expect_same_results(a, b);
}

TEST_F(Run, ResumeRefusesSceneOverrides) {
  const fs::path a = dir_ / "a.h5";
  ASSERT_EQ(oedo("run " + kScene + " --stop-after 1 -o " + a.string()), 0);
  EXPECT_EQ(oedo("run --resume " + a.string() + " --set bonds.fragility=3"), 2);
}

}  // namespace
}  // namespace oedo
