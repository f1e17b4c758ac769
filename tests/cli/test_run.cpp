// `oedo run` end to end: a run stopped after step k and resumed equals the uninterrupted run bit
// for bit (timing columns aside), and the same scene and seed give the same file content.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>
#include <fstream>
#include <sstream>
#include <string>

#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "oedo/io/output_file.hpp"

namespace oedo {
namespace {

namespace fs = std::filesystem;

/// A wait status as a shell reports it: the exit code, or -1 if the process did not exit.
int exit_code(int raw) { return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1; }

int oedo(const std::string& args, const std::string& stderr_path = "/dev/null") {
  return exit_code(std::system((std::string(OEDO_BINARY) + " " + args + " > /dev/null 2> " + stderr_path).c_str()));
}

/// Waits for a child started by start_oedo: its exit code, or -1.
int wait_for(pid_t pid) {
  int status = 0;
  return waitpid(pid, &status, 0) == pid ? exit_code(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Overwrites one coordinate of a stored snapshot in place, as a corrupted disk or a bad script would.
void poke_position(const fs::path& file, int snapshot, int sphere, int axis, double value) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const std::string name = "/snapshots/" + std::to_string(snapshot) + "/position";
  const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  ASSERT_GE(d, 0) << name;
  const hid_t space = H5Dget_space(d);
  hsize_t dims[2];
  H5Sget_simple_extent_dims(space, dims, nullptr);
  std::vector<double> x(dims[0] * dims[1]);
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
  x[sphere * 3 + axis] = value;
  H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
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

// One Newton iteration per pass cannot settle a step: the run goes on to the end, writes the
// whole file and exits 3 with a warning that counts the unsettled steps; a resumed run counts the
// steps of its earlier part too.
TEST_F(Run, UnsettledStepsEndTheRunWithExitCode3AndAWholeFile) {
  const fs::path out = dir_ / "unsettled.h5", err = dir_ / "unsettled.err";
  const std::string scene = kScene + " --set solver.max_iterations=1 --set solver.max_passes=1";
  ASSERT_EQ(oedo("run -q " + scene + " --stop-after 2 -o " + out.string()), 0);
  EXPECT_EQ(oedo("run -q --resume " + out.string(), err.string()), 3);
  const auto steps = read_steps(out);
  const std::size_t n = steps.at("settled").size();
  ASSERT_GT(n, 2u);
  EXPECT_EQ(snapshot_count(out), static_cast<int>(n) + 1);
  const auto unsettled = std::count(steps.at("settled").begin(), steps.at("settled").end(), 0.0);
  ASSERT_GT(unsettled, 2) << "the two steps before the resume are unsettled too";
  EXPECT_NE(slurp(err).find(std::to_string(unsettled) + " of " + std::to_string(n) + " pressure steps ended unsettled"),
            std::string::npos)
      << slurp(err);
  // A run whose steps all settle still exits 0.
  EXPECT_EQ(oedo("run -q " + kScene + " -o " + (dir_ / "settled.h5").string()), 0);
}

/// A small explicit run whose pressure steps last about a second each (20000 capped steps), from
/// P/P_o = 0.1 to p_max: long enough to be signalled within a step.
std::vector<std::string> slow_explicit_run(const std::string& p_max) {
  return {"run", "-q", "--solver", "explicit", "--set", "system.N=16", "--set", "initial.N_a=8", "--set",
          "system.n_t=60", "--set", "pressure.P_1=0.1", "--set", "pressure.P_max=" + p_max, "--set",
          "solver.explicit_stop_displacement=1e-12", "--set", "solver.explicit_max_steps=20000"};
}

std::string joined(const std::vector<std::string>& args) {
  std::string out;
  for (const auto& a : args) out += a + " ";
  return out;
}

/// oedo with args and -o output in a child process (stdout discarded, stderr to err), for the tests
/// that signal a run under way: its pid, once the output path exists (the first checkpoint,
/// snapshot 0, written just before the first step starts), or -1.
pid_t start_oedo(std::vector<std::string> args, const fs::path& output, const fs::path& err) {
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid > 0) {
    for (int t = 0; t < 2000 && !fs::exists(output); ++t) usleep(5000);
    if (fs::exists(output)) return pid;
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    return -1;
  }
  std::freopen("/dev/null", "w", stdout);
  std::freopen(err.c_str(), "w", stderr);
  args.insert(args.begin(), "oedo");
  args.push_back("-o");
  args.push_back(output.string());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(OEDO_BINARY, argv.data());
  _exit(127);
}

// Ctrl-C twice within a pressure step leaves at once (exit 130, a line on stderr); the file at the
// output path holds the checkpoint before that step, from which --resume ends exactly as a run that
// was never interrupted. The step is a long explicit one (20000 capped steps, about a second).
TEST_F(Run, SecondInterruptLeavesWithinTheStepAndTheFileResumes) {
  const std::vector<std::string> args = slow_explicit_run("0.1");
  const fs::path whole = dir_ / "whole.h5", cut = dir_ / "cut.h5", err = dir_ / "cut.err";
  ASSERT_EQ(oedo(joined(args) + "-o " + whole.string()), 3);  // the capped step is unsettled: exit 3

  const pid_t pid = start_oedo(args, cut, err);
  ASSERT_GT(pid, 0) << "no checkpoint at " << cut;
  kill(pid, SIGINT);
  usleep(50000);  // let the first be handled: a second one pending with it would merge into one
  kill(pid, SIGINT);
  ASSERT_EQ(wait_for(pid), 128 + SIGINT) << slurp(err);
  EXPECT_NE(slurp(err).find("interrupted within a pressure step"), std::string::npos) << slurp(err);
  EXPECT_EQ(snapshot_count(cut), 1) << "only the start was checkpointed";

  EXPECT_EQ(oedo("run -q --resume " + cut.string()), 3);
  expect_same_results(whole, cut);
}

// One Ctrl-C stops after the current pressure step and exits 130, not 0: a study script that resumes
// unfinished runs must not take the stopped one for a finished one. The file is whole and resumes
// to the uninterrupted results. Three long explicit steps (about a second each).
TEST_F(Run, FirstInterruptStopsAfterTheStepWithExit130AndTheFileResumes) {
  const std::vector<std::string> args = slow_explicit_run("0.16");
  const fs::path whole = dir_ / "whole.h5", cut = dir_ / "cut.h5", err = dir_ / "cut.err";
  ASSERT_EQ(oedo(joined(args) + "-o " + whole.string()), 3);  // capped steps are unsettled: exit 3
  ASSERT_EQ(read_steps(whole).at("pressure").size(), 3u);

  const pid_t pid = start_oedo(args, cut, err);
  ASSERT_GT(pid, 0) << "no checkpoint at " << cut;
  kill(pid, SIGINT);
  ASSERT_EQ(wait_for(pid), 128 + SIGINT) << slurp(err);
  EXPECT_NE(slurp(err).find("stopped after step 1 of 3"), std::string::npos) << slurp(err);
  EXPECT_EQ(read_steps(cut).at("pressure").size(), 1u) << "the step under way when Ctrl-C came is kept";

  EXPECT_EQ(oedo("run -q --resume " + cut.string()), 3);
  expect_same_results(whole, cut);
}

TEST_F(Run, ResumeRefusesSceneOverrides) {
  const fs::path a = dir_ / "a.h5", err = dir_ / "err.txt";
  ASSERT_EQ(oedo("run " + kScene + " --stop-after 1 -o " + a.string()), 0);
  EXPECT_EQ(oedo("run --resume " + a.string() + " --set bonds.fragility=3", err.string()), 2);
  EXPECT_NE(slurp(err).find("only solver.threads can change"), std::string::npos) << slurp(err);
  EXPECT_EQ(oedo("run --resume " + a.string() + " --set solver.threads=0", err.string()), 2);
  EXPECT_NE(slurp(err).find("solver.threads"), std::string::npos) << slurp(err);
  EXPECT_EQ(read_steps(a).at("pressure").size(), 1u) << "a refused resume must not touch the file";
}

// The thread count may change on resume (it changes only the sums' rounding): the resumed steps
// run with the new count, as a run started with it would, and each step records its count.
TEST_F(Run, ResumeMayChangeTheThreadCountAndEachStepRecordsIt) {
  const fs::path split = dir_ / "split.h5";
  ASSERT_EQ(oedo("run " + kScene + " --stop-after 1 -o " + split.string()), 0);
  ASSERT_EQ(oedo("run --resume " + split.string() + " --set solver.threads=2"), 0);
  const std::vector<double> threads = read_steps(split).at("threads");
  ASSERT_GT(threads.size(), 1u);
  EXPECT_EQ(threads.front(), 1.0);
  for (std::size_t i = 1; i < threads.size(); ++i) EXPECT_EQ(threads[i], 2.0) << "row " << i;
}

// NaN enters the run through the state it resumes from; the run must stop at the first step,
// say which sphere holds it, exit non-zero, and leave the file with the steps written before.
TEST_F(Run, NonFiniteStateStopsTheRunNamingTheSphereAndKeepsTheFile) {
  const fs::path a = dir_ / "a.h5", err = dir_ / "stderr.txt";
  ASSERT_EQ(oedo("run " + kScene + " --stop-after 2 -o " + a.string()), 0);
  ASSERT_EQ(snapshot_count(a), 3);
  poke_position(a, 2, 5, 0, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(oedo("run --resume " + a.string(), err.string()), 1);
  const std::string message = slurp(err);
  EXPECT_NE(message.find("sphere 5"), std::string::npos) << message;
  EXPECT_NE(message.find("non-finite"), std::string::npos) << message;
  EXPECT_EQ(read_steps(a).at("pressure").size(), 2u) << "the steps before the NaN must stay in the file";
  EXPECT_EQ(snapshot_count(a), 3);
  EXPECT_FALSE(fs::exists(a.string() + ".partial"));
}

TEST_F(Run, InfinitePositionIsNamedToo) {
  const fs::path a = dir_ / "a.h5", err = dir_ / "stderr.txt";
  ASSERT_EQ(oedo("run " + kScene + " --stop-after 1 -o " + a.string()), 0);
  poke_position(a, 1, 0, 2, std::numeric_limits<double>::infinity());
  EXPECT_EQ(oedo("run --resume " + a.string(), err.string()), 1);
  EXPECT_NE(slurp(err).find("sphere 0"), std::string::npos) << slurp(err);
  EXPECT_EQ(read_steps(a).at("pressure").size(), 1u);
}

}  // namespace
}  // namespace oedo
