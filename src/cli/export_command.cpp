// `oedo export`: one snapshot as a file ParaView (.vtk) or OVITO (.xyz) opens.
#include <cstdio>
#include <fmt/format.h>

#include "commands.hpp"
#include "oedo/io/export.hpp"
#include "oedo/model/model.hpp"
#include "oedo/io/output_file.hpp"
#include "oedo/scene/errors.hpp"
#include "oedo/scene/scene_io.hpp"

namespace oedo::cli {

void add_export_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("export", "write a snapshot as legacy VTK (ParaView) or extended XYZ (OVITO)");
  auto path = std::make_shared<std::string>();
  auto output = std::make_shared<std::string>();
  auto snapshot = std::make_shared<int>(-1);
  cmd->add_option("FILE", *path, "an oedo HDF5 file")->required();
  cmd->add_option("-o,--output", *output, "output file: NAME.vtk or NAME.xyz")->required();
  cmd->add_option("-s,--snapshot", *snapshot, "snapshot index (-1 = the last)")->capture_default_str();
  cmd->callback([path, output, snapshot] {
    const std::string ext = std::filesystem::path(*output).extension().string();
    if (ext != ".vtk" && ext != ".xyz")
      throw InputError("--output " + *output + ": the extension must be .vtk (ParaView) or .xyz (OVITO)");
    const Scene scene = parse_scene(read_header(*path).scene_toml, *path + ":/scene");
    const double a = Model::from_scene(scene).a;
    const State state = read_snapshot(*path, *snapshot);
    if (ext == ".vtk")
      write_vtk(*output, state, a);
    else
      write_extended_xyz(*output, state, a);
    std::printf("wrote %s (%d spheres, %d bonds)\n", output->c_str(), state.size(), state.bonds.size());
  });
}

}  // namespace oedo::cli
