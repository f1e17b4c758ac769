// `oedo build`: the initial state of a scene, written as snapshot 0 of a new file.
#include <cstdio>
#include <fmt/format.h>

#include "commands.hpp"
#include "oedo/build/initial_state.hpp"
#include "oedo/energy/terms.hpp"
#include "oedo/io/output_file.hpp"
#include "oedo/scene/scene_io.hpp"
#include "scene_input.hpp"
#include "summary_text.hpp"

namespace oedo::cli {

void add_build_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("build", "build the initial state of a scene and write it to an HDF5 file");
  auto input = std::make_shared<SceneInput>();
  auto output = std::make_shared<std::string>("initial.h5");
  input->add_to(*cmd);
  cmd->add_option("-o,--output", *output, "output file (HDF5)")->capture_default_str();
  cmd->callback([input, output] {
    const Scene scene = input->load();
    const Model model = Model::from_scene(scene);
    State state = build_initial_state(scene, model);
    if (model.loading == LoadingModel::slab) state.slab = slab_membership(state, model.a);
    OutputFile file = OutputFile::create(*output, make_header(scene), state);
    file.write_snapshot(0, state, {{"pressure", 0.0}});
    file.commit();
    std::fputs(summary_text(state, model, 0.0).c_str(), stdout);
    std::fputs(fmt::format("wrote {}\n", *output).c_str(), stdout);
  });
}

}  // namespace oedo::cli
