#include <cstdio>

#include "commands.hpp"
#include "oedo/scene/scene_io.hpp"
#include "scene_input.hpp"

namespace oedo::cli {

void add_scene_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("scene", "print a scene as TOML with every key, its unit and meaning");
  auto input = std::make_shared<SceneInput>();
  input->add_to(*cmd);
  cmd->callback([input] { std::fputs(documented_scene_toml(input->load()).c_str(), stdout); });
}

}  // namespace oedo::cli
