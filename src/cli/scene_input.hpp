#pragma once
// The scene options every command that builds or runs shares: an optional SCENE file and --set.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "oedo/io/output_file.hpp"
#include "oedo/scene/scene_io.hpp"
#include "oedo/solve/blas_library.hpp"

namespace oedo::cli {

struct SceneInput {
  std::string file;
  std::vector<std::string> overrides;

  void add_to(CLI::App& cmd) {
    cmd.add_option("SCENE", file, "scene file (TOML); none = the built-in default scene (see `oedo scene`)");
    cmd.add_option("--set", overrides, "override a scene key, e.g. --set bonds.fragility=4 (repeatable)")
        ->type_name("KEY=VALUE");
  }
  /// The scene file (if any), then --set, then `extra` (options that stand for scene keys).
  Scene load(const std::vector<std::string>& extra = {}) const {
    std::vector<std::string> all = overrides;
    all.insert(all.end(), extra.begin(), extra.end());
    return load_scene(file.empty() ? std::nullopt : std::optional<std::filesystem::path>(file), all);
  }
};

inline RunHeader make_header(const Scene& scene) {
  RunHeader header;
  header.scene_toml = scene_to_toml(scene);
  header.seed = scene.seed;
  header.blas = blas_description();
  return header;
}

}  // namespace oedo::cli
