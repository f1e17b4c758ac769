#include "oedo/energy/dof_map.hpp"

#include <algorithm>
#include <cmath>

#include "oedo/energy/rotation.hpp"

namespace oedo {

DofMap DofMap::build(const State& state, const Model& model) {
  DofMap m;
  const int n = state.size();
  m.translation.resize(n);
  m.rotation.assign(n, -1);
  int next = 0;
  for (int i = 0; i < n; ++i, next += 3) m.translation[i] = next;
  // A bond is what exerts torque, whatever the mode: every bonded sphere rotates.
  const std::vector<int> count = state.bonds.count_per_sphere(n);
  for (int i = 0; i < n; ++i)
    if (count[i] > 0) {
      m.rotation[i] = next;
      next += 3;
    }
  if (model.loading == LoadingModel::piston) {
    m.wall_bottom = next++;
    m.wall_top = next++;
  }
  if (model.loading == LoadingModel::bulk && model.box_mode != BoxMode::fixed) {
    m.box_mode = model.box_mode;
    m.box_strain = next++;
  }
  m.size = next;
  return m;
}

int DofMap::rotating_spheres() const {
  return static_cast<int>(std::count_if(rotation.begin(), rotation.end(), [](int r) { return r >= 0; }));
}

void apply_step(State& state, const DofMap& dofs, const Eigen::VectorXd& step) {
  for (int i = 0; i < state.size(); ++i) {
    state.position[i] += step.segment<3>(dofs.translation[i]);
    if (dofs.rotation[i] >= 0)
      state.orientation[i] =
          (rotation_from_vector(step.segment<3>(dofs.rotation[i])) * state.orientation[i]).normalized();
  }
  if (dofs.wall_bottom >= 0) state.walls.bottom += step[dofs.wall_bottom];
  if (dofs.wall_top >= 0) state.walls.top += step[dofs.wall_top];
  if (dofs.box_strain >= 0) {
    const double stretch = std::exp(step[dofs.box_strain]);
    const int first = dofs.box_mode == BoxMode::iso ? 0 : 2;
    for (int c = first; c < 3; ++c) {
      state.box.length[c] *= stretch;
      for (auto& x : state.position) x[c] *= stretch;
    }
  }
}

std::vector<int> DofMap::groups() const {
  std::vector<int> start(size, 0);
  for (std::size_t i = 0; i < translation.size(); ++i) {
    start[translation[i]] = 1;
    if (rotation[i] >= 0) start[rotation[i]] = 1;
  }
  for (int k : {wall_bottom, wall_top, box_strain})
    if (k >= 0) start[k] = 1;
  std::vector<int> group(size);
  int g = -1;
  for (int k = 0; k < size; ++k) {
    if (start[k] || k == 0) ++g;
    group[k] = g;
  }
  return group;
}

}  // namespace oedo
