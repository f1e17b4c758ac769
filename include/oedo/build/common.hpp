#pragma once
// Geometry shared by the builders. Lengths are in units of 2a, so the sphere radius is the same
// number as Model::a; two spheres overlap when their centres are closer than 2a minus a rounding
// tolerance (exact contacts, at 2a up to the last bit, are not overlaps).
namespace oedo {

inline constexpr double kSphereRadius = 0.5;
inline constexpr double kSphereDiameter = 2.0 * kSphereRadius;
inline constexpr double kOverlapTolerance = 1e-9;

}  // namespace oedo
