#pragma once
// Snapshots in formats that visualization tools open: legacy VTK PolyData for ParaView (sphere
// centres with a radius for the Glyph filter, bonds as lines between their pins), and extended
// XYZ for OVITO (positions, radius, aggregate, orientation; OVITO builds no bonds from it).
#include <filesystem>

#include "oedo/model/state.hpp"

namespace oedo {

void write_vtk(const std::filesystem::path& path, const State& state, double a);
void write_extended_xyz(const std::filesystem::path& path, const State& state, double a);

}  // namespace oedo
