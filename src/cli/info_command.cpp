// `oedo info`: what a file holds, and a summary of one of its snapshots.
#include <cstdio>
#include <fmt/format.h>

#include "commands.hpp"
#include "oedo/io/output_file.hpp"
#include "oedo/scene/scene_io.hpp"
#include "summary_text.hpp"

namespace oedo::cli {

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "summarize an oedo HDF5 file: N, phi, H, bonds, contacts, overlap, energies");
  auto path = std::make_shared<std::string>();
  auto snapshot = std::make_shared<int>(-1);
  cmd->add_option("FILE", *path, "an oedo HDF5 file")->required();
  cmd->add_option("-s,--snapshot", *snapshot, "snapshot index (-1 = the last)")->capture_default_str();
  cmd->callback([path, snapshot] {
    const RunHeader header = read_header(*path);
    const Scene scene = parse_scene(header.scene_toml, *path + ":/scene");
    const Model model = Model::from_scene(scene);
    const int count = snapshot_count(*path);
    const State state = read_snapshot(*path, *snapshot);
    const auto attributes = read_snapshot_attributes(*path, *snapshot);
    const auto p = attributes.find("pressure");
    const double pressure = p == attributes.end() ? 0.0 : p->second;
    const int shown = *snapshot < 0 ? count - 1 : *snapshot;
    std::string out = fmt::format("file            {}  (oedo {}, schema {}, seed {})\n", *path, header.oedo_version,
                                  header.schema_version, header.seed);
    if (!header.blas.empty()) out += fmt::format("blas            {}\n", header.blas);
    out += fmt::format("snapshot        {} of 0..{}\n", shown, count - 1);
    out += summary_text(state, model, pressure);
    std::fputs(out.c_str(), stdout);
  });
}

}  // namespace oedo::cli
