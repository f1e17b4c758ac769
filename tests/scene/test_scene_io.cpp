// Scene <-> TOML: exact round trips of the default and of a changed scene, the documented dump,
// --set parsing of every type, and load_scene's order (file, overrides, validation).
#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "oedo/scene/scene_io.hpp"
#include "scene/scene_test_util.hpp"

namespace oedo {
namespace {

namespace fs = std::filesystem;

/// A fresh directory per test, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            (std::string("oedo_scene_") + info->test_suite_name() + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  fs::path write(const std::string& name, const std::string& text) const {
    const auto file = path_ / name;
    fs::create_directories(file.parent_path());
    std::ofstream(file) << text;
    return file;
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

TEST(SceneToml, DefaultRoundTrip) {
  const Scene s;
  const std::string text = scene_to_toml(s);
  const Scene back = parse_scene(text, "dump.toml");
  test::expect_same_scene(back, s);
  EXPECT_EQ(scene_to_toml(back), text);
}

TEST(SceneToml, ChangedSceneRoundTripsBitForBit) {
  Scene s = test::changed_scene();
  s.system.theta_min = 0.1 + 0.2;  // 0.30000000000000004
  s.pressure.ratio = std::nextafter(s.pressure.ratio, 2.0);
  s.pressure.first = 1e-300;
  s.core.barrier_onset = 0.0;
  const std::string text = scene_to_toml(s);
  EXPECT_NE(text, scene_to_toml(Scene{}));
  const Scene back = parse_scene(text, "dump.toml");
  test::expect_same_scene(back, s);
  EXPECT_EQ(back.system.theta_min, 0.1 + 0.2);
  EXPECT_EQ(back.pressure.ratio, s.pressure.ratio);
  EXPECT_EQ(back.pressure.first, 1e-300);
  EXPECT_EQ(back.initial.file, s.initial.file);
  EXPECT_EQ(scene_to_toml(back), text);
}

TEST(SceneToml, EveryKeyAppearsWithItsTomlType) {
  const Scene s;
  for (const std::string& text : {scene_to_toml(s), documented_scene_toml(s)}) {
    const toml::table table = toml::parse(text);
    for (const auto& p : scene_parameters()) {
      const toml::node_view node = table.at_path(p.key);
      ASSERT_TRUE(node) << p.key << " missing from\n" << text;
      switch (p.type) {
        case ParamType::integer:
        case ParamType::uint64:
          EXPECT_TRUE(node.is_integer()) << p.key;
          break;
        case ParamType::real:
          EXPECT_TRUE(node.is_floating_point()) << p.key;
          break;
        case ParamType::boolean:
          EXPECT_TRUE(node.is_boolean()) << p.key;
          break;
        case ParamType::string:
        case ParamType::enumeration:
          EXPECT_TRUE(node.is_string()) << p.key;
          break;
      }
    }
  }
  const std::string text = scene_to_toml(s);
  EXPECT_NE(text.find("[bonds]\nmode = \"breakable\"\nl_o = 0.5\n"), std::string::npos) << text;
  EXPECT_NE(text.find("P_max = 10000.0\n"), std::string::npos) << text;
  EXPECT_EQ(text.rfind("seed = 1\n", 0), 0u) << text;
}

TEST(SceneToml, DocumentedDumpReparsesToTheDefault) {
  const std::string text = documented_scene_toml(Scene{});
  const Scene back = parse_scene(text, "oedo scene");
  test::expect_same_scene(back, Scene{});
}

TEST(SceneToml, DocumentedDumpCommentsEveryKey) {
  const std::string text = documented_scene_toml(Scene{});
  for (const auto& p : scene_parameters()) {
    const std::string line = std::string(p.name()) + " = " + format_value(p.get(Scene{})) + "\n";
    const auto at = text.find("\n" + line);
    ASSERT_NE(at, std::string::npos) << p.key;
    // The two lines above the key: its meaning, then unit and allowed values.
    const auto doc_start = text.rfind("\n# ", text.rfind("\n# ", at - 1) - 1);
    const std::string doc = text.substr(doc_start, at - doc_start);
    EXPECT_NE(doc.find(std::string(p.meaning)), std::string::npos) << p.key << doc;
    EXPECT_NE(doc.find("allowed: " + p.allowed()), std::string::npos) << p.key << doc;
    if (!p.unit.empty() && p.unit != "1") {
      EXPECT_NE(doc.find("unit: " + std::string(p.unit)), std::string::npos) << p.key << doc;
    }
  }
  EXPECT_NE(text.find("# unit: E_d/E_o; allowed: number in (0, 1e8]"), std::string::npos);
  EXPECT_NE(text.find("# unit: rad; allowed: number in (0, 3.141592653589793)"), std::string::npos);
}

TEST(SceneToml, KeysLeftOutKeepDefaultsAndTablesMayBeDotted) {
  const Scene s = parse_scene("seed = 7\nbonds.l_o = 0.25\n[pressure]\nP_max = 100\n", "t.toml");
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.bonds.rest_length, 0.25);
  EXPECT_EQ(s.pressure.max, 100.0);  // an integer is fine for a double key
  EXPECT_EQ(s.system.N, Scene{}.system.N);
  EXPECT_EQ(parse_scene("", "empty.toml").system.N, Scene{}.system.N);
}

TEST(SceneToml, ReportsTheFirstErrorInFileOrder) {
  // toml++ sorts keys ("bonds" < "system"); the user reads top to bottom.
  try {
    parse_scene("[system]\nN = \"x\"\n[bonds]\nfragility = -1\n", "order.toml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("order.toml:2: system.N"), std::string::npos) << e.what();
  }
}

TEST(Override, EveryType) {
  Scene s;
  apply_override(s, "seed=42");
  EXPECT_EQ(s.seed, 42u);
  apply_override(s, "seed=+9223372036854775807");
  EXPECT_EQ(s.seed, 9223372036854775807ull);
  apply_override(s, "system.N=1000");
  EXPECT_EQ(s.system.N, 1000);
  apply_override(s, "initial.column_missing=-1");
  EXPECT_EQ(s.initial.column_missing, -1);
  apply_override(s, "bonds.fragility=1e-3");
  EXPECT_EQ(s.bonds.fragility, 1e-3);
  apply_override(s, "box.Lx=12");
  EXPECT_EQ(s.box.Lx, 12.0);
  apply_override(s, "  bonds.l_o =  .25 ");
  EXPECT_EQ(s.bonds.rest_length, 0.25);
  apply_override(s, "core.hard_limit=false");
  EXPECT_FALSE(s.core.hard_limit);
  apply_override(s, "core.hard_limit=true");
  EXPECT_TRUE(s.core.hard_limit);
  apply_override(s, "bonds.mode=permanent");
  EXPECT_EQ(s.bonds.mode, BondMode::permanent);
  apply_override(s, "bonds.mode=\"none\"");
  EXPECT_EQ(s.bonds.mode, BondMode::none);
  apply_override(s, "loading.model='bulk'");
  EXPECT_EQ(s.loading.model, LoadingModel::bulk);
  apply_override(s, "initial.file=runs/a=b.txt");  // only the first '=' splits
  EXPECT_EQ(s.initial.file, "runs/a=b.txt");
  apply_override(s, "initial.file=\"with space.txt\"");
  EXPECT_EQ(s.initial.file, "with space.txt");
  apply_override(s, "initial.file=");
  EXPECT_EQ(s.initial.file, "");
}

TEST(Override, EveryKeyAcceptsItsOwnDumpText) {
  for (const auto& p : scene_parameters()) {
    if (p.type == ParamType::string) continue;  // --set takes strings raw, no escapes
    Scene s;
    const ParamValue alt = test::alternate(p, p.get(s));
    apply_override(s, std::string(p.key) + "=" + format_value(alt));
    EXPECT_EQ(format_value(p.get(s)), format_value(alt)) << p.key;
  }
}

TEST(LoadScene, NoFileIsTheDefaultScene) {
  test::expect_same_scene(load_scene(std::nullopt, {}), Scene{});
}

TEST(LoadScene, FileThenOverridesInOrder) {
  TempDir dir;
  const auto file = dir.write("scene.toml", "[system]\nN = 256\nn_t = 300\ntheta_min = 0.16\n");
  const Scene s = load_scene(file, {"system.N=512", "system.N=128", "bonds.fragility=1"});
  EXPECT_EQ(s.system.N, 128);
  EXPECT_EQ(s.system.pins_per_sphere, 300);
  EXPECT_EQ(s.bonds.fragility, 1.0);
}

TEST(LoadScene, ValidatesAfterTheOverrides) {
  TempDir dir;
  // Too small a box for the file's l_a, rescued by an override; the reverse fails.
  const auto file = dir.write("scene.toml", "[box]\nLx = 2.5\n");
  EXPECT_THROW(load_scene(file, {}), InputError);
  EXPECT_EQ(load_scene(file, {"box.Lx=4"}).box.Lx, 4.0);
  EXPECT_THROW(load_scene(std::nullopt, {"box.Ly=3"}), InputError);
}

TEST(LoadScene, InitialFileIsRelativeToTheSceneFile) {
  TempDir dir;
  dir.write("runs/pos.txt", "0 0 0\n");
  const auto file =
      dir.write("runs/scene.toml", "[initial]\nkind = \"file\"\nfile = \"pos.txt\"\n");
  const Scene s = load_scene(file, {});
  EXPECT_EQ(fs::path(s.initial.file), (dir.path() / "runs" / "pos.txt").lexically_normal());
  // An override is the shell's path, taken as given.
  const auto other = dir.write("other.txt", "0 0 0\n");
  EXPECT_EQ(load_scene(file, {"initial.file=" + other.string()}).initial.file, other.string());
}

TEST(LoadScene, DumpOfALoadedSceneLoadsAgain) {
  TempDir dir;
  const Scene s =
      load_scene(std::nullopt, {"bonds.mode=permanent", "system.N=64", "pressure.protocol=linear"});
  const auto file = dir.write("dump.toml", documented_scene_toml(s));
  test::expect_same_scene(load_scene(file, {}), s);
}

}  // namespace
}  // namespace oedo
