// The oedo command as a user runs it: help everywhere, build -> info -> export, and every class
// of bad input giving one message that names the key and value, exit code 2, and no file written.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "oedo/scene/scene_io.hpp"

namespace oedo {
namespace {

namespace fs = std::filesystem;

struct Result {
  int status;
  std::string output;  // stdout and stderr
};

Result run(const std::string& args) {
  const std::string command = std::string(OEDO_BINARY) + " " + args + " 2>&1";
  Result r{-1, ""};
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe)) r.output += buffer.data();
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    // A parameterized test's name holds a '/' (Suite/param): one directory, not a nested one that
    // TearDown would remove while leaving its parent behind in /tmp.
    std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::replace(name.begin(), name.end(), '/', '_');
    dir_ = fs::temp_directory_path() / ("oedo_cli_" + std::to_string(::getpid()) + "_" + name);
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  bool directory_empty_but(const std::string& keep) const {
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().filename() != keep) return false;
    return true;
  }
  fs::path dir_;
};

TEST_F(Cli, HelpForEveryCommand) {
  for (const char* cmd : {"", "scene", "build", "info", "run", "export"}) {
    const Result r = run(std::string(cmd) + " --help");
    EXPECT_EQ(r.status, 0) << cmd;
    EXPECT_NE(r.output.find("Usage"), std::string::npos) << cmd << ": " << r.output;
  }
}

TEST_F(Cli, SceneDumpIsTheDefaultSceneAndReparses) {
  const Result r = run("scene");
  ASSERT_EQ(r.status, 0);
  EXPECT_NE(r.output.find("fragility = 9.0"), std::string::npos) << r.output;
  const Scene parsed = parse_scene(r.output, "oedo scene");
  EXPECT_EQ(scene_to_toml(parsed), scene_to_toml(Scene{}));
}

TEST_F(Cli, BuildInfoExport) {
  const std::string h5 = path("two.h5");
  Result r = run("build --set initial.kind=two_spheres -o " + h5);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("N               2"), std::string::npos) << r.output;
  r = run("info " + h5);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("N               2"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bonds"), std::string::npos);
  // The file names the BLAS of the process that wrote it, as --version does.
  const Result version = run("--version");
  const std::size_t at = version.output.find("blas: ");
  ASSERT_NE(at, std::string::npos) << version.output;
  const std::string blas = version.output.substr(at + 6, version.output.find('\n', at) - at - 6);
  EXPECT_NE(r.output.find("blas            " + blas + "\n"), std::string::npos) << r.output;
  for (const char* ext : {".vtk", ".xyz"}) {
    const std::string out = path(std::string("two") + ext);
    r = run("export " + h5 + " -o " + out);
    ASSERT_EQ(r.status, 0) << r.output;
    std::ifstream in(out);
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first, std::string(ext) == ".vtk" ? "# vtk DataFile Version 3.0" : "2");
  }
}

struct BadInput {
  std::string name;
  std::string scene_text;  // written to scene.toml when non-empty
  std::string args;        // after "build"
  std::vector<std::string> expected;  // all must appear in the message
};
void PrintTo(const BadInput& b, std::ostream* os) { *os << b.name; }

class CliBadInput : public Cli, public ::testing::WithParamInterface<BadInput> {};

TEST_P(CliBadInput, OneMessageExitTwoNoFile) {
  const BadInput& b = GetParam();
  std::string args = b.args;
  if (!b.scene_text.empty()) {
    std::ofstream(path("scene.toml")) << b.scene_text;
    args = path("scene.toml") + " " + args;
  }
  const Result r = run("build " + args + " -o " + path("out.h5"));
  EXPECT_EQ(r.status, 2) << r.output;
  for (const auto& e : b.expected) EXPECT_NE(r.output.find(e), std::string::npos) << "missing '" << e << "' in: " << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  EXPECT_TRUE(directory_empty_but("scene.toml")) << "a file was written";
}

INSTANTIATE_TEST_SUITE_P(
    Paths, CliBadInput,
    ::testing::Values(
        BadInput{"unknown_key", "", "--set bonds.lo=0.5", {"bonds.lo", "bonds.l_o"}},
        BadInput{"wrong_type", "", "--set system.N=ten", {"system.N", "ten"}},
        BadInput{"out_of_range", "", "--set bonds.fragility=-1", {"bonds.fragility", "-1"}},
        BadInput{"unknown_key_in_file", "[bonds]\nfragilty = 4\n", "", {"fragilty", "scene.toml"}},
        BadInput{"wrong_type_in_file", "[system]\nN = 1.5\n", "", {"system.N", "1.5"}},
        BadInput{"toml_syntax", "[system\nN = 3\n", "", {"scene.toml"}},
        BadInput{"missing_scene_file", "", "/nonexistent/scene.toml", {"/nonexistent/scene.toml"}},
        BadInput{"pins_cannot_be_placed", "", "--set system.n_t=300 --set system.N=16", {"system.n_t", "300", "theta_min"}},
        BadInput{"breaks_at_creation", "", "--set bonds.fragility=0.0001 --set bonds.l_a=0.6", {"bonds.fragility", "bonds.l_a"}},
        BadInput{"box_too_small", "", "--set box.Lx=2", {"box.Lx", "2"}},
        BadInput{"N_does_not_fit", "", "--set loading.model=bulk --set initial.kind=random --set box.Lz=3.5 --set system.N=500",
                 {"system.N", "500"}},
        BadInput{"missing_import_file", "", "--set initial.kind=file --set initial.file=/nonexistent.txt",
                 {"initial.file", "/nonexistent.txt"}}),
    [](const ::testing::TestParamInfo<BadInput>& info) { return info.param.name; });

TEST_F(Cli, SceneFileBuildsAndOverridesApply) {
  std::ofstream(path("scene.toml")) << "[initial]\nkind = \"tetrahedron\"\n[bonds]\nmode = \"permanent\"\n";
  const Result r = run("build " + path("scene.toml") + " --set bonds.fragility=4 -o " + path("t.h5"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("N               4"), std::string::npos) << r.output;
  const Result info = run("info " + path("t.h5"));
  EXPECT_EQ(info.status, 0);
}

}  // namespace
}  // namespace oedo
