#include "oedo/io/export.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace oedo {
namespace {

/// Writes the text to "<path>.partial" and renames it, so a failed export leaves nothing behind.
void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path partial = path.string() + ".partial";
  std::FILE* f = std::fopen(partial.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write " + partial.string());
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) {
    std::filesystem::remove(partial);
    throw std::runtime_error("cannot write " + partial.string());
  }
  std::filesystem::rename(partial, path);
}

}  // namespace

void write_vtk(const std::filesystem::path& path, const State& state, double a) {
  const int n = state.size(), m = state.bonds.size();
  std::string s = "# vtk DataFile Version 3.0\noedo snapshot: spheres (radius) and bonds (pin to pin)\nASCII\n";
  s += "DATASET POLYDATA\n";
  s += fmt::format("POINTS {} double\n", n + 2 * m);
  for (const auto& x : state.position) s += fmt::format("{:.17g} {:.17g} {:.17g}\n", x.x(), x.y(), x.z());
  // A bond across a periodic face is drawn to the image of j it holds.
  for (const Bond& b : state.bonds.bonds()) {
    const Eigen::Vector3d pi = state.position[b.i] + state.pin_offset(b.i, b.p, a);
    const Eigen::Vector3d pj = state.position[b.i] + state.separation(b) + state.pin_offset(b.j, b.q, a);
    s += fmt::format("{:.17g} {:.17g} {:.17g}\n{:.17g} {:.17g} {:.17g}\n", pi.x(), pi.y(), pi.z(), pj.x(), pj.y(),
                     pj.z());
  }
  s += fmt::format("VERTICES {} {}\n", n, 2 * n);
  for (int i = 0; i < n; ++i) s += fmt::format("1 {}\n", i);
  s += fmt::format("LINES {} {}\n", m, 3 * m);
  for (int k = 0; k < m; ++k) s += fmt::format("2 {} {}\n", n + 2 * k, n + 2 * k + 1);
  s += fmt::format("POINT_DATA {}\nSCALARS radius double 1\nLOOKUP_TABLE default\n", n + 2 * m);
  for (int i = 0; i < n + 2 * m; ++i) s += i < n ? fmt::format("{:.17g}\n", a) : "0\n";
  s += "SCALARS aggregate int 1\nLOOKUP_TABLE default\n";
  for (int i = 0; i < n + 2 * m; ++i) s += fmt::format("{}\n", i < n ? state.aggregate[i] : -1);
  write_atomically(path, s);
}

void write_extended_xyz(const std::filesystem::path& path, const State& state, double a) {
  const auto& L = state.box.length;
  double lz = L.z();
  if (!state.box.periodic_z) {
    lz = state.has_walls ? state.walls.top : 0.0;
    for (const auto& x : state.position) lz = std::max(lz, x.z() + a);
  }
  std::string s = fmt::format("{}\n", state.size());
  s += fmt::format(
      "Lattice=\"{:.17g} 0 0 0 {:.17g} 0 0 0 {:.17g}\" Origin=\"0 0 {:.17g}\" pbc=\"T T {}\" "
      "Properties=species:S:1:pos:R:3:radius:R:1:aggregate:I:1:orientation:R:4\n",
      L.x(), L.y(), state.box.periodic_z ? L.z() : lz - (state.has_walls ? state.walls.bottom : 0.0),
      state.has_walls ? state.walls.bottom : 0.0, state.box.periodic_z ? "T" : "F");
  for (int i = 0; i < state.size(); ++i) {
    const auto& x = state.position[i];
    const auto& q = state.orientation[i];
    s += fmt::format("S {:.17g} {:.17g} {:.17g} {:.17g} {} {:.17g} {:.17g} {:.17g} {:.17g}\n", x.x(), x.y(), x.z(), a,
                     state.aggregate[i], q.w(), q.x(), q.y(), q.z());
  }
  write_atomically(path, s);
}

}  // namespace oedo
