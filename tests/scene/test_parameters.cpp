// The registry: the exact key set, distinct bindings, defaults that pass their own ranges, and
// the checks and number formats the rest of the scene layer relies on.
#include <algorithm>
#include <cmath>
#include <set>

#include "scene/scene_test_util.hpp"

namespace oedo {
namespace {

// Later sections (e.g. [solver]) add rows; these keys must stay, spelt exactly so.
TEST(Parameters, HasEveryDocumentedKeyOnce) {
  const std::set<std::string> expected = {"seed",
                                          "system.N",
                                          "system.n_t",
                                          "system.theta_min",
                                          "box.Lx",
                                          "box.Ly",
                                          "box.Lz",
                                          "bonds.mode",
                                          "bonds.l_o",
                                          "bonds.l_a",
                                          "bonds.fragility",
                                          "bonds.breaking",
                                          "core.c_core",
                                          "core.k_c",
                                          "core.hard_limit",
                                          "core.barrier_onset",
                                          "loading.model",
                                          "loading.box",
                                          "pressure.protocol",
                                          "pressure.P_1",
                                          "pressure.ratio",
                                          "pressure.step",
                                          "pressure.P_max",
                                          "initial.kind",
                                          "initial.N_a",
                                          "initial.g_c",
                                          "initial.phi",
                                          "initial.column_layers",
                                          "initial.column_missing",
                                          "initial.file"};
  std::set<std::string> actual;
  for (const auto& p : scene_parameters()) {
    EXPECT_TRUE(actual.insert(std::string(p.key)).second) << "duplicate key " << p.key;
    EXPECT_FALSE(p.meaning.empty()) << p.key;
    EXPECT_TRUE(p.get && p.set) << p.key;
    if (p.type == ParamType::integer || p.type == ParamType::uint64 || p.type == ParamType::real) {
      EXPECT_FALSE(p.unit.empty()) << p.key;
    }
  }
  for (const auto& key : expected) EXPECT_TRUE(actual.count(key)) << "missing " << key;
}

TEST(Parameters, TopLevelKeysComeFirst) {
  bool seen_section = false;
  for (const auto& p : scene_parameters()) {
    if (!p.section().empty()) {
      seen_section = true;
    } else {
      EXPECT_FALSE(seen_section) << p.key << " would land inside the previous table";
    }
  }
}

TEST(Parameters, DefaultsPassTheirOwnRanges) {
  const Scene s;
  for (const auto& p : scene_parameters()) {
    const auto rule = p.check(p.get(s));
    EXPECT_FALSE(rule.has_value()) << p.key << ": " << rule.value_or("");
  }
}

TEST(Parameters, DefaultsComeFromScene) {
  const Scene s;
  EXPECT_EQ(std::get<std::int64_t>(find_parameter("system.N")->get(s)), s.system.N);
  EXPECT_EQ(std::get<double>(find_parameter("bonds.l_o")->get(s)), s.bonds.rest_length);
  EXPECT_EQ(std::get<double>(find_parameter("pressure.ratio")->get(s)), s.pressure.ratio);
  EXPECT_EQ(std::get<std::string>(find_parameter("bonds.breaking")->get(s)), "all");
  EXPECT_EQ(std::get<std::string>(find_parameter("loading.model")->get(s)), "piston");
}

// A copy-pasted row bound to the wrong field would change some other key.
TEST(Parameters, EachBindingWritesOnlyItsOwnField) {
  const Scene base;
  for (const auto& p : scene_parameters()) {
    Scene s;
    const ParamValue alt = test::alternate(p, p.get(s));
    p.set(s, alt);
    EXPECT_EQ(format_value(p.get(s)), format_value(alt)) << p.key;
    for (const auto& q : scene_parameters()) {
      if (q.key == p.key) continue;
      EXPECT_EQ(format_value(q.get(s)), format_value(q.get(base)))
          << "setting " << p.key << " changed " << q.key;
    }
  }
}

TEST(Parameters, MappedToTheNamedSceneFields) {
  Scene s;
  find_parameter("bonds.l_o")->set(s, 0.25);
  find_parameter("bonds.l_a")->set(s, 0.375);
  find_parameter("core.k_c")->set(s, 7.0);
  find_parameter("pressure.P_1")->set(s, 0.5);
  find_parameter("initial.N_a")->set(s, std::int64_t{8});
  find_parameter("initial.g_c")->set(s, 0.125);
  find_parameter("system.n_t")->set(s, std::int64_t{300});
  find_parameter("seed")->set(s, std::int64_t{9007199254740993});
  EXPECT_EQ(s.bonds.rest_length, 0.25);
  EXPECT_EQ(s.bonds.creation_length, 0.375);
  EXPECT_EQ(s.core.stiffness, 7.0);
  EXPECT_EQ(s.pressure.first, 0.5);
  EXPECT_EQ(s.initial.aggregate_size, 8);
  EXPECT_EQ(s.initial.contact_gap, 0.125);
  EXPECT_EQ(s.system.pins_per_sphere, 300);
  EXPECT_EQ(s.seed, 9007199254740993ull);
}

TEST(Parameters, EveryEnumWordMapsToADistinctValue) {
  for (const auto& p : scene_parameters()) {
    if (p.type != ParamType::enumeration) continue;
    for (const auto w : p.words) {
      Scene s;
      p.set(s, std::string(w));
      EXPECT_EQ(std::get<std::string>(p.get(s)), w) << p.key;
    }
  }
  Scene s;
  find_parameter("bonds.breaking")->set(s, std::string("most_stretched"));
  EXPECT_EQ(s.bonds.breaking, BreakRule::most_stretched);
  find_parameter("initial.kind")->set(s, std::string("file"));
  EXPECT_EQ(s.initial.kind, InitialKind::file);
  find_parameter("loading.box")->set(s, std::string("iso"));
  EXPECT_EQ(s.loading.box, BoxMode::iso);
}

TEST(Parameters, ChecksNameTheRule) {
  const auto* f = find_parameter("bonds.fragility");
  EXPECT_EQ(f->check(-1.0).value_or(""), "must be in (0, 1e8] (E_d/E_o)");
  EXPECT_FALSE(f->check(4.0).has_value());
  EXPECT_TRUE(f->check(std::nan("")).has_value());
  EXPECT_TRUE(f->check(HUGE_VAL).has_value());
  EXPECT_EQ(find_parameter("system.N")->check(std::int64_t{0}).value_or(""),
            "must be in [1, 10000000]");
  EXPECT_EQ(find_parameter("seed")->check(std::int64_t{-1}).value_or(""),
            "must be in [0, 9223372036854775807]");
  EXPECT_EQ(find_parameter("initial.N_a")->check(std::int64_t{12}).value_or(""),
            "must be a power of two in [1, 1048576]");
  EXPECT_FALSE(find_parameter("initial.N_a")->check(std::int64_t{64}).has_value());
  EXPECT_EQ(find_parameter("bonds.mode")->check(std::string("brittle")).value_or(""),
            "must be one of none|permanent|breakable");
  EXPECT_EQ(find_parameter("system.N")->check(1.5).value_or(""), "expected an integer");
  EXPECT_EQ(find_parameter("core.barrier_onset")->allowed(), "number in [0, 1)");
  EXPECT_EQ(find_parameter("core.hard_limit")->allowed(), "true or false");
}

TEST(Parameters, SuggestsTheClosestKey) {
  EXPECT_EQ(closest_key("bonds.lo").value_or(""), "bonds.l_o");
  EXPECT_EQ(closest_key("system.n").value_or(""), "system.N");
  EXPECT_EQ(closest_key("l_o").value_or(""), "bonds.l_o");
  EXPECT_EQ(closest_key("presure.P_max").value_or(""), "pressure.P_max");
  EXPECT_FALSE(closest_key("completely.unrelated_thing").has_value());
}

TEST(Parameters, DoublesPrintShortestExactAndAsFloats) {
  EXPECT_EQ(format_double(10.0), "10.0");
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(1e-300), "1e-300");
  EXPECT_EQ(format_double(1e20), "1e20");
  EXPECT_EQ(format_number(1e-5), "1e-5");
  EXPECT_EQ(format_number(-1.5e-7), "-1.5e-7");
  EXPECT_EQ(format_double(-0.0), "-0.0");
  EXPECT_EQ(format_double(1.2589254117941673), "1.2589254117941673");
  EXPECT_EQ(format_number(10.0), "10");
  EXPECT_EQ(format_value(ParamValue{std::string("a\"b\\c\n")}), "\"a\\\"b\\\\c\\n\"");
  EXPECT_EQ(format_value(ParamValue{std::int64_t{-3}}), "-3");
  EXPECT_EQ(format_value(ParamValue{true}), "true");
}

}  // namespace
}  // namespace oedo
