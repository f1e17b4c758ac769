// Scene <-> TOML. toml++ does the parsing; this file maps its nodes, and --set text, onto registry
// values, and writes every registry key back. Messages are "<origin>:<line>: <key> = <value>:
// <rule>" for files and "--set: <key> = <value>: <rule>" for overrides.
#include "oedo/scene/scene_io.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>
#include <system_error>

#include "oedo/scene/parameters.hpp"

namespace oedo {

namespace {

[[noreturn]] void fail(const std::string& message) { throw InputError(message); }

std::string where(std::string_view origin, const toml::source_region& region) {
  std::string s(origin);
  if (region.begin.line > 0) s += ":" + std::to_string(region.begin.line);
  return s;
}

// "unknown key 'bonds.lo' in scene.toml:3 (did you mean 'bonds.l_o'?)"
std::string unknown_key_message(std::string_view key, std::string_view at) {
  std::string msg = "unknown key '" + std::string(key) + "' in " + std::string(at);
  if (const auto near = closest_key(key)) msg += " (did you mean '" + std::string(*near) + "'?)";
  return msg;
}

// How a file's value reads in a message: as the user would have typed it.
std::string node_text(const toml::node& n) {
  if (const auto* v = n.as_integer()) return std::to_string(v->get());
  if (const auto* v = n.as_floating_point()) return format_double(v->get());  // 10.0, not 10
  if (const auto* v = n.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* v = n.as_string()) return format_value(ParamValue{v->get()});
  if (n.is_table()) return "a table";
  std::ostringstream os;
  n.visit([&](const auto& x) { os << x; });
  return os.str();
}

std::string type_expectation(const Parameter& p) {
  switch (p.type) {
    case ParamType::integer:
    case ParamType::uint64:
      return "expected an integer";
    case ParamType::real:
      return "expected a number";
    case ParamType::boolean:
      return "expected true or false";
    case ParamType::string:
      return "expected a string";
    case ParamType::enumeration:
      return "expected a quoted word, " + p.allowed();
  }
  return "unexpected type";
}

// The value of a TOML node for a parameter, or nullopt if its type is wrong. An integer is a
// fine number; a float is not a fine integer (10.0 spheres is almost certainly a mistake).
std::optional<ParamValue> node_value(const Parameter& p, const toml::node& n) {
  switch (p.type) {
    case ParamType::integer:
    case ParamType::uint64:
      if (const auto* v = n.as_integer()) return ParamValue{v->get()};
      return std::nullopt;
    case ParamType::real:
      if (const auto* v = n.as_floating_point()) return ParamValue{v->get()};
      if (const auto* v = n.as_integer()) return ParamValue{static_cast<double>(v->get())};
      return std::nullopt;
    case ParamType::boolean:
      if (const auto* v = n.as_boolean()) return ParamValue{v->get()};
      return std::nullopt;
    case ParamType::string:
    case ParamType::enumeration:
      if (const auto* v = n.as_string()) return ParamValue{v->get()};
      return std::nullopt;
  }
  return std::nullopt;
}

struct Leaf {
  std::string key;
  const toml::node* node;      ///< nullptr for an empty unknown table
  toml::source_region region;  ///< of the key
};

bool is_section_prefix(std::string_view path) {
  const std::string prefix = std::string(path) + ".";
  return std::any_of(scene_parameters().begin(), scene_parameters().end(),
                     [&](const Parameter& p) { return p.key.starts_with(prefix); });
}

// Flattens nested tables into dotted keys. A registry key is a leaf even if the user wrote a
// table there (so the type error names it); an unknown table is entered so that its first key
// can be named with a suggestion.
void flatten(const toml::table& table, const std::string& prefix, std::string_view origin,
             std::vector<Leaf>& out) {
  for (const auto& [k, node] : table) {
    if (k.str().find('.') != std::string_view::npos)
      fail("unknown key '\"" + std::string(k.str()) + "\"' in " + where(origin, k.source()) +
           " (a quoted key with a dot is one key; write it unquoted)");
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const auto* sub = node.as_table();
    if (sub != nullptr && find_parameter(key) == nullptr) {
      if (sub->empty() && !is_section_prefix(key))
        out.push_back(Leaf{key, nullptr, k.source()});
      else
        flatten(*sub, key, origin, out);
      continue;
    }
    out.push_back(Leaf{key, &node, k.source()});
  }
}

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string_view unquote(std::string_view s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front())
    return s.substr(1, s.size() - 2);
  return s;
}

// The value of a --set text for a parameter, or an error text.
std::variant<ParamValue, std::string> text_value(const Parameter& p, std::string_view text) {
  switch (p.type) {
    case ParamType::integer:
    case ParamType::uint64: {
      std::string_view t = text;
      if (t.starts_with('+')) t.remove_prefix(1);
      std::int64_t v = 0;
      const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
      if (ec == std::errc::result_out_of_range)
        return std::string("out of range of a 64-bit integer");
      if (t.empty() || ec != std::errc{} || ptr != t.data() + t.size()) return type_expectation(p);
      return ParamValue{v};
    }
    case ParamType::real: {
      std::string_view t = text;
      if (t.starts_with('+')) t.remove_prefix(1);
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
      if (ec == std::errc::result_out_of_range) return std::string("out of range of a double");
      if (t.empty() || ec != std::errc{} || ptr != t.data() + t.size()) return type_expectation(p);
      return ParamValue{v};
    }
    case ParamType::boolean:
      if (text == "true") return ParamValue{true};
      if (text == "false") return ParamValue{false};
      return type_expectation(p);
    case ParamType::string:
    case ParamType::enumeration:
      return ParamValue{std::string(unquote(text))};
  }
  return type_expectation(p);
}

std::string read_scene_file(const std::filesystem::path& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (!std::filesystem::exists(status)) fail("scene file '" + file.string() + "' not found");
  if (std::filesystem::is_directory(status))
    fail("scene file '" + file.string() + "' is a directory, expected a TOML file");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) fail("cannot read scene file '" + file.string() + "'");
  return text.str();
}

// One "# ..." comment line per key: what it means, then unit and allowed values.
void append_doc(std::string& out, const Parameter& p) {
  out += "# ";
  out += p.meaning;
  out += "\n# ";
  if (!p.unit.empty())
    out += "unit: " + std::string(p.unit == "1" ? "dimensionless" : p.unit) + "; ";
  out += "allowed: " + p.allowed() + "\n";
}

constexpr std::string_view documented_header =
    "# oedo scene: every parameter with its value. Keys left out of a scene file keep the values\n"
    "# printed by `oedo scene`; `--set key=value` overrides a key after the file is read.\n"
    "# Units are reduced: lengths in the sphere diameter 2a, energies in E_o = k l_o^2 / 2,\n"
    "# pressures in P_o = k l_o / (pi a^2), stiffnesses in k, angles in rad.\n"
    "# Rules between keys, checked after all overrides:\n"
    "#   bonds.mode = breakable: l_max = l_o (1 + sqrt(fragility)) must exceed l_a;\n"
    "#   box.Lx, box.Ly (and box.Lz in bulk, when nonzero) must exceed 2 (1 + bonds.l_a);\n"
    "#   system.n_t >= 1 unless bonds.mode = none; n_t (1 - cos(theta_min / 2)) <= 2;\n"
    "#   pressure.P_max >= pressure.P_1, at most 1000000 pressures;\n"
    "#   initial.column_missing in [-1, 3 column_layers - 1]; initial.N_a <= system.N (sediment);\n"
    "#   initial.kind = file needs a readable initial.file; loading.model = bulk needs\n"
    "#   initial.kind = random or file; random in a bulk box of given Lz: N pi/6 / V <= 0.5.\n";

std::string render(const Scene& scene, bool documented) {
  const auto& params = scene_parameters();
  std::string out;
  if (documented) out += documented_header;

  auto emit = [&](const Parameter& p) {
    if (documented) {
      if (!out.empty() && out.back() == '\n' && !out.ends_with("]\n")) out += "\n";
      append_doc(out, p);
    }
    out += std::string(p.name()) + " = " + format_value(p.get(scene)) + "\n";
  };

  for (const auto& p : params)
    if (p.section().empty()) emit(p);

  std::vector<std::string_view> sections;
  for (const auto& p : params)
    if (!p.section().empty() &&
        std::find(sections.begin(), sections.end(), p.section()) == sections.end())
      sections.push_back(p.section());

  for (const auto section : sections) {
    if (!out.empty()) out += "\n";
    out += "[" + std::string(section) + "]\n";
    for (const auto& p : params)
      if (p.section() == section) emit(p);
  }
  return out;
}

}  // namespace

Scene parse_scene(std::string_view toml_text, std::string_view origin) {
  toml::table table;
  try {
    table = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    std::string msg(origin);
    msg +=
        ":" + std::to_string(e.source().begin.line) + ":" + std::to_string(e.source().begin.column);
    msg += ": TOML syntax error: ";
    msg += e.description();
    fail(msg);
  }

  std::vector<Leaf> leaves;
  flatten(table, "", origin, leaves);
  // toml++ tables are sorted by key; report problems in the order of the file.
  std::stable_sort(leaves.begin(), leaves.end(), [](const Leaf& a, const Leaf& b) {
    return std::pair(a.region.begin.line, a.region.begin.column) <
           std::pair(b.region.begin.line, b.region.begin.column);
  });

  Scene scene;
  for (const auto& leaf : leaves) {
    const Parameter* p = find_parameter(leaf.key);
    if (p == nullptr || leaf.node == nullptr)
      fail(unknown_key_message(leaf.key, where(origin, leaf.region)));
    const std::string at = where(origin, leaf.node->source());
    const auto value = node_value(*p, *leaf.node);
    if (!value)
      fail(at + ": " + leaf.key + " = " + node_text(*leaf.node) + ": " + type_expectation(*p));
    if (const auto rule = p->check(*value))
      fail(at + ": " + leaf.key + " = " + node_text(*leaf.node) + ": " + *rule);
    p->set(scene, *value);
  }
  return scene;
}

std::string_view override_key(std::string_view assignment) {
  const auto eq = assignment.find('=');
  return eq == std::string_view::npos ? std::string_view{} : trim(assignment.substr(0, eq));
}

void apply_override(Scene& scene, std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos)
    fail("--set '" + std::string(assignment) +
         "': expected key=value, e.g. --set bonds.fragility=4");
  const auto key = override_key(assignment);
  const auto text = trim(assignment.substr(eq + 1));
  if (key.empty())
    fail("--set '" + std::string(assignment) + "': no key before '=', expected key=value");
  const Parameter* p = find_parameter(key);
  if (p == nullptr) fail(unknown_key_message(key, "--set"));
  const auto value = text_value(*p, text);
  const std::string shown = "--set: " + std::string(key) + " = " + std::string(text) + ": ";
  if (const auto* error = std::get_if<std::string>(&value)) fail(shown + *error);
  const auto& v = std::get<ParamValue>(value);
  if (const auto rule = p->check(v)) fail(shown + *rule);
  p->set(scene, v);
}

Scene load_scene(const std::optional<std::filesystem::path>& file,
                 const std::vector<std::string>& overrides) {
  Scene scene;
  if (file) {
    scene = parse_scene(read_scene_file(*file), file->string());
    // A scene and its data travel together; the path in the file is relative to the file.
    const std::filesystem::path data(scene.initial.file);
    if (!data.empty() && data.is_relative() && !file->parent_path().empty())
      scene.initial.file = (file->parent_path() / data).lexically_normal().string();
  }
  for (const auto& assignment : overrides) apply_override(scene, assignment);
  validate_scene(scene);
  return scene;
}

std::string scene_to_toml(const Scene& scene) { return render(scene, false); }

std::string documented_scene_toml(const Scene& scene) { return render(scene, true); }

}  // namespace oedo
