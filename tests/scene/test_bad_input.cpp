// Every class of bad input raises InputError with a one-line message that names the key and the
// value given (and, where it helps, the rule): files, --set overrides and cross-key validation.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "oedo/scene/scene_io.hpp"
#include "scene/scene_test_util.hpp"

namespace oedo {
namespace {

enum class Source {
  file,       ///< input is TOML text, parsed as "bad.toml"
  set,        ///< input is one --set argument, applied to Scene{}
  overrides,  ///< input is newline-separated --set arguments, then validate (load_scene)
};

struct BadInput {
  const char* name;
  Source source;
  std::string input;
  std::vector<std::string> expected;  ///< substrings of the message
};

std::ostream& operator<<(std::ostream& os, const BadInput& b) { return os << b.name; }

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

void run(const BadInput& b) {
  switch (b.source) {
    case Source::file:
      parse_scene(b.input, "bad.toml");
      break;
    case Source::set: {
      Scene s;
      apply_override(s, b.input);
      break;
    }
    case Source::overrides:
      load_scene(std::nullopt, lines(b.input));
      break;
  }
}

class BadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputTest, RaisesInputErrorNamingKeyAndValue) {
  const BadInput& b = GetParam();
  try {
    run(b);
    FAIL() << "accepted: " << b.input;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "not one line: " << msg;
    for (const auto& part : b.expected)
      EXPECT_NE(msg.find(part), std::string::npos) << "'" << part << "' not in: " << msg;
  }
}

const BadInput bad_inputs[] = {
    // --- files: values out of range
    {"FileFragilityNegative",
     Source::file,
     "[bonds]\nfragility = -1\n",
     {"bad.toml:2: ", "bonds.fragility = -1: must be in (0, 1e8] (E_d/E_o)"}},
    {"FileFloatShownAsFloat",
     Source::file,
     "[bonds]\nfragility = -1.0\n",
     {"bonds.fragility = -1.0"}},
    {"FileSeedNegative",
     Source::file,
     "seed = -3\n",
     {"bad.toml:1", "seed = -3: must be in [0, 9223372036854775807]"}},
    {"FileThetaTooLarge",
     Source::file,
     "[system]\ntheta_min = 4.0\n",
     {"system.theta_min = 4.0", "in (0, 3.14159", "(rad)"}},
    {"FileAggregateNotPowerOfTwo",
     Source::file,
     "[initial]\nN_a = 12\n",
     {"initial.N_a = 12", "a power of two"}},
    {"FileGapOne", Source::file, "[initial]\ng_c = 1\n", {"initial.g_c = 1", "[0, 1)"}},
    {"FilePhiTooDense", Source::file, "[initial]\nphi = 0.6\n", {"initial.phi = 0.6", "(0, 0.5]"}},
    {"FileRatioOne", Source::file, "[pressure]\nratio = 1\n", {"pressure.ratio = 1", "(1, 1e6]"}},
    {"FileNotFinite", Source::file, "[core]\nc_core = inf\n", {"core.c_core = inf", "(0, 1e6]"}},
    {"FileEnumWord",
     Source::file,
     "[bonds]\nmode = \"brittle\"\n",
     {"bonds.mode = \"brittle\"", "none|permanent|breakable"}},
    {"FileEnumNotString",
     Source::file,
     "[loading]\nmodel = 2\n",
     {"loading.model = 2", "slab|piston|bulk"}},
    // --- files: wrong types
    {"FileIntGivenString",
     Source::file,
     "[system]\nN = \"ten\"\n",
     {"bad.toml:2", "system.N = \"ten\": expected an integer"}},
    {"FileIntGivenFloat",
     Source::file,
     "[system]\nN = 10.0\n",
     {"system.N = 10.0: expected an integer"}},
    {"FileIntGivenArray",
     Source::file,
     "[system]\nN = [1, 2]\n",
     {"system.N = [", "expected an integer"}},
    {"FileIntGivenTable",
     Source::file,
     "[system.N]\nx = 1\n",
     {"system.N = a table", "expected an integer"}},
    {"FileDoubleGivenString",
     Source::file,
     "[box]\nLx = \"11\"\n",
     {"box.Lx = \"11\": expected a number"}},
    {"FileBoolGivenInt",
     Source::file,
     "[core]\nhard_limit = 1\n",
     {"core.hard_limit = 1: expected true or false"}},
    {"FileStringGivenInt",
     Source::file,
     "[initial]\nfile = 3\n",
     {"initial.file = 3: expected a string"}},
    // --- files: unknown keys and syntax
    {"FileUnknownKey",
     Source::file,
     "[bonds]\nlo = 0.3\n",
     {"unknown key 'bonds.lo' in bad.toml:2", "(did you mean 'bonds.l_o'?)"}},
    {"FileUnknownSection",
     Source::file,
     "[bond]\nl_o = 0.3\n",
     {"unknown key 'bond.l_o'", "did you mean 'bonds.l_o'"}},
    {"FileKeyInWrongPlace", Source::file, "l_o = 0.3\n", {"unknown key 'l_o'", "'bonds.l_o'"}},
    {"FileUnknownEmptyTable",
     Source::file,
     "[nonsense]\n",
     {"unknown key 'nonsense'", "bad.toml:1"}},
    {"FileUnknownNoSuggestion",
     Source::file,
     "[system]\nzzzzzzzzzzzz = 1\n",
     {"unknown key 'system.zzzzzzzzzzzz' in bad.toml:2"}},
    {"FileQuotedDottedKey", Source::file, "\"bonds.l_o\" = 0.3\n", {"unknown key '\"bonds.l_o\"'"}},
    {"FileSyntaxError",
     Source::file,
     "seed = 1\n[bonds\nl_o = 1\n",
     {"bad.toml:2:", "TOML syntax error"}},
    {"FileDuplicateKey",
     Source::file,
     "[bonds]\nl_o = 0.3\nl_o = 0.4\n",
     {"bad.toml:3", "TOML syntax error"}},
    // --- --set
    {"SetWithoutEquals", Source::set, "bonds.fragility", {"--set 'bonds.fragility'", "key=value"}},
    {"SetWithoutKey", Source::set, "=3", {"--set '=3'", "no key"}},
    {"SetUnknownKey",
     Source::set,
     "bonds.lo=0.3",
     {"unknown key 'bonds.lo' in --set", "did you mean 'bonds.l_o'"}},
    {"SetIntGivenWord",
     Source::set,
     "system.N=ten",
     {"--set: system.N = ten: expected an integer"}},
    {"SetIntGivenExponent", Source::set, "system.N=1e3", {"system.N = 1e3: expected an integer"}},
    {"SetIntGivenFloat", Source::set, "system.N=10.5", {"system.N = 10.5: expected an integer"}},
    {"SetIntEmpty", Source::set, "system.N=", {"system.N = : expected an integer"}},
    {"SetIntOverflow",
     Source::set,
     "seed=99999999999999999999",
     {"seed = 99999999999999999999", "out of range"}},
    {"SetIntOutOfRange", Source::set, "system.N=0", {"system.N = 0: must be in [1, 10000000]"}},
    {"SetDoubleGivenWord",
     Source::set,
     "bonds.fragility=abc",
     {"bonds.fragility = abc: expected a number"}},
    {"SetDoubleTrailing",
     Source::set,
     "bonds.fragility=1.5x",
     {"bonds.fragility = 1.5x", "expected a number"}},
    {"SetDoubleNegative",
     Source::set,
     "bonds.fragility=-1",
     {"bonds.fragility = -1: must be in (0,"}},
    {"SetDoubleNan", Source::set, "pressure.ratio=nan", {"pressure.ratio = nan", "(1, 1e6]"}},
    {"SetBoolGivenYes",
     Source::set,
     "core.hard_limit=yes",
     {"core.hard_limit = yes: expected true or false"}},
    {"SetEnumWord",
     Source::set,
     "initial.kind=lattice",
     {"initial.kind = lattice", "sediment|random|two_spheres|tetrahedron|column|file"}},
    // --- cross-key validation (after overrides)
    {"BreakableBondBreaksAtOnce",
     Source::overrides,
     "bonds.l_o=0.1\nbonds.fragility=0.01\nbonds.l_a=0.2",
     {"bonds.l_a = 0.2", "l_max", "bonds.fragility", "0.01", "0.11", "breakable"}},
    {"BoxTooNarrow", Source::overrides, "box.Lx=2.5", {"box.Lx = 2.5", "bonds.l_a", "3"}},
    {"BoxTooNarrowForLa", Source::overrides, "bonds.l_a=1\nbox.Ly=3.5", {"box.Ly = 3.5", "= 4"}},
    {"BulkBoxTooLow",
     Source::overrides,
     "loading.model=bulk\ninitial.kind=random\nbox.Lz=2",
     {"box.Lz = 2", "must exceed"}},
    {"BulkDerivedBoxTooLow",
     Source::overrides,
     "loading.model=bulk\ninitial.kind=random\nsystem.N=10\ninitial.phi=0.5",
     {"box.Lz = 0", "system.N = 10", "initial.phi = 0.5"}},
    {"BulkRandomTooDense",
     Source::overrides,
     "loading.model=bulk\ninitial.kind=random\nbox.Lz=3.5",
     {"system.N = 500", "box.Lz = 3.5", "phi = 0.61", "0.5"}},
    {"BulkNeedsRandomOrFile",
     Source::overrides,
     "loading.model=bulk",
     {"loading.model = bulk", "initial.kind = sediment"}},
    {"BondsNeedPins", Source::overrides, "system.n_t=0", {"system.n_t = 0", "bonds.mode = none"}},
    {"PinsDoNotFit",
     Source::overrides,
     "system.n_t=1000",
     {"system.n_t = 1000", "system.theta_min = 0.2"}},
    // The paper's n_t = 400 at the default theta_min: the caps would fit (0.99 of the sphere), but
    // random sequential addition jams at 0.547 (about 218 pins).
    {"PinsJamBeforeTheyFit",
     Source::overrides,
     "system.n_t=400",
     {"system.n_t = 400", "system.theta_min = 0.2", "jamming"}},
    {"RandomStartBelowOneDiameter",
     Source::overrides,
     "initial.kind=random\nsystem.N=1",
     {"initial.phi = 0.3", "system.N = 1", "less than one diameter", "initial.phi must be below"}},
    {"PinsDoNotFitWide",
     Source::overrides,
     "system.theta_min=1.5",
     {"system.n_t = 200", "system.theta_min = 1.5"}},
    {"PmaxBelowP1",
     Source::overrides,
     "pressure.P_max=0.001",
     {"pressure.P_max = 0.001", "pressure.P_1 = 0.01"}},
    {"TooManyGeometricPressures",
     Source::overrides,
     "pressure.ratio=1.0000001",
     {"pressure.ratio = 1.0000001", "pressures"}},
    {"TooManyLinearPressures",
     Source::overrides,
     "pressure.protocol=linear\npressure.step=1e-5",
     {"pressure.step = 1e-5", "pressure.P_max = 10000"}},
    {"ColumnMissingOutOfRange",
     Source::overrides,
     "initial.column_layers=2\ninitial.column_missing=6",
     {"initial.column_missing = 6", "initial.column_layers = 2", "[0, 5]"}},
    {"FileKindWithoutFile",
     Source::overrides,
     "initial.kind=file",
     {"initial.file = \"\"", "initial.kind = file"}},
    {"FileKindMissingFile",
     Source::overrides,
     "initial.kind=file\ninitial.file=/nonexistent/oedo/x.txt",
     {"initial.file = \"/nonexistent/oedo/x.txt\"", "not a readable file"}},
    {"FileKindDirectory",
     Source::overrides,
     "initial.kind=file\ninitial.file=/",
     {"initial.file = \"/\""}},
    {"AggregateLargerThanSystem",
     Source::overrides,
     "system.N=8",
     {"initial.N_a = 16", "system.N = 8"}},
    {"RmsNormWithNewton",
     Source::overrides,
     "solver.residual_norm=rms",
     {"solver.residual_norm = rms", "solver.kind = newton", "solver.kind = lbfgs"}},
    {"UnknownResidualNorm",
     Source::set,
     "solver.residual_norm=l2",
     {"solver.residual_norm = l2", "max|rms"}},
    {"ConjugateGradientsWithLbfgs",
     Source::overrides,
     "solver.kind=lbfgs\nsolver.newton_linear=cg",
     {"solver.newton_linear = cg", "solver.kind = lbfgs", "solver.kind = newton"}},
    {"UnknownNewtonLinearSolver",
     Source::set,
     "solver.newton_linear=lu",
     {"solver.newton_linear = lu", "cholmod|cg|auto"}},
};

INSTANTIATE_TEST_SUITE_P(Scene, BadInputTest, ::testing::ValuesIn(bad_inputs),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(LoadSceneErrors, MissingFileIsNamed) {
  try {
    load_scene(std::filesystem::path("/nonexistent/oedo/scene.toml"), {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'/nonexistent/oedo/scene.toml' not found"),
              std::string::npos)
        << e.what();
  }
}

TEST(LoadSceneErrors, FileErrorsNameTheFile) {
  const auto file = std::filesystem::temp_directory_path() / "oedo_scene_bad_type.toml";
  { std::ofstream(file) << "# a comment\n[system]\nN = 1.5\n"; }
  try {
    load_scene(file, {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ":3: system.N = 1.5: expected an integer"),
              std::string::npos)
        << e.what();
  }
  std::filesystem::remove(file);
}

// A Scene built in code skips parse_scene; validate_scene must still check each key's range.
TEST(ValidateScene, ChecksSingleKeyRangesOfAProgrammaticScene) {
  Scene s;
  s.bonds.fragility = -2.0;
  try {
    validate_scene(s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bonds.fragility = -2: must be in (0, 1e8]"),
              std::string::npos)
        << e.what();
  }
  s = Scene{};
  s.seed = 18446744073709551615ull;  // beyond TOML's integers
  try {
    validate_scene(s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("seed = 18446744073709551615: must be in [0, "),
              std::string::npos)
        << e.what();
  }
  s = Scene{};
  s.loading.model = static_cast<LoadingModel>(7);
  EXPECT_THROW(validate_scene(s), InputError);
}

TEST(ValidateScene, AcceptsTheDefaultAndTheSupportedVariants) {
  EXPECT_NO_THROW(validate_scene(Scene{}));
  EXPECT_NO_THROW(load_scene(std::nullopt, {"loading.model=bulk", "initial.kind=random"}));
  EXPECT_NO_THROW(
      load_scene(std::nullopt, {"loading.model=bulk", "initial.kind=random", "box.Lz=5"}));
  EXPECT_NO_THROW(load_scene(std::nullopt, {"bonds.mode=none", "system.n_t=0"}));
  EXPECT_NO_THROW(load_scene(std::nullopt, {"initial.kind=column", "initial.column_missing=23"}));
  EXPECT_NO_THROW(load_scene(std::nullopt, {"pressure.protocol=linear", "pressure.step=1"}));
  EXPECT_NO_THROW(load_scene(std::nullopt, {"bonds.fragility=0.04", "loading.model=slab"}));
}

}  // namespace
}  // namespace oedo
