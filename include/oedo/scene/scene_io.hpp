#pragma once
// Scenes to and from TOML, through the registry of parameters.hpp. Every input error, in a file,
// in a --set override or between parameters, is an InputError whose one-line message names the
// key, the value given and what is allowed. The dump reads back to the same Scene bit for bit.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "oedo/scene/errors.hpp"
#include "oedo/scene/scene.hpp"

namespace oedo {

/// A scene from TOML text: keys left out keep their Scene{} default. Checks each key's type and
/// range; cross-parameter rules are validate_scene's. `origin` names the text in messages
/// ("scene.toml:12: bonds.fragility = -1: must be > 0 (E_d/E_o)").
Scene parse_scene(std::string_view toml_text, std::string_view origin);

/// Applies one "key=value" (a --set argument). The value is read by the key's registry type:
/// integers, numbers (1e-3), true/false, enum words or strings (quotes optional).
void apply_override(Scene& scene, std::string_view assignment);

/// The key of a "key=value" as apply_override reads it (trimmed; empty without '=' or key).
std::string_view override_key(std::string_view assignment);

/// Every key's range again (a Scene may be built in code), then the cross-parameter rules.
void validate_scene(const Scene& scene);

/// The scene of a run: the file (none = the built-in default scene), then the overrides in
/// order, then validation. A relative initial.file in the file is taken relative to the file.
Scene load_scene(const std::optional<std::filesystem::path>& file,
                 const std::vector<std::string>& overrides);

/// Every key, one table per section; doubles in their shortest exact form, so that
/// parse_scene(scene_to_toml(s)) == s.
std::string scene_to_toml(const Scene& scene);

/// scene_to_toml with a header on units and cross rules and, per key, its meaning, unit and
/// allowed values. `oedo scene` prints this for Scene{}.
std::string documented_scene_toml(const Scene& scene);

}  // namespace oedo
