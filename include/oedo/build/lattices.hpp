#pragma once
// Small bodies for the checks of paper Sec. IV A, neighbours at centre distance `spacing` (2a:
// touching; build_initial_state always uses 2a), centred laterally in the box (Lx/2, Ly/2) with
// the lowest centres at z = a.
#include <Eigen/Core>
#include <vector>

namespace oedo {

/// Two spheres, one above the other along z.
std::vector<Eigen::Vector3d> two_spheres(double Lx, double Ly, double spacing = 1.0);

/// A regular tetrahedron of four mutually touching spheres, one face flat on the bottom
/// (spheres 0-2 at z = a, sphere 3 on top).
std::vector<Eigen::Vector3d> tetrahedron(double Lx, double Ly, double spacing = 1.0);

/// `layers` equilateral triangles of side `spacing`, each directly above the previous at
/// vertical spacing `spacing` (Fig. 4 of the paper). Sphere 3 l + k is corner k of layer l;
/// `missing` (-1 for none) removes that one. Throws InputError naming initial.column_layers or
/// initial.column_missing.
std::vector<Eigen::Vector3d> triangular_column(int layers, int missing, double Lx, double Ly, double spacing = 1.0);

}  // namespace oedo
