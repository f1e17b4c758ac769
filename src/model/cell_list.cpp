#include "oedo/model/cell_list.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace oedo {

CellList::CellList(const PeriodicBox& box, const std::vector<Eigen::Vector3d>& positions,
                   double cutoff)
    : box_(box), positions_(&positions), cutoff_(cutoff) {
  std::array<int, 3> n{};
  std::array<double, 3> lo{}, width{};
  for (int c = 0; c < 3; ++c) {
    double extent;
    if (box.periodic(c)) {
      if (box.length[c] <= 2.0 * cutoff)
        throw std::logic_error("cell list: periodic box length must exceed twice the cutoff");
      lo[c] = 0.0;
      extent = box.length[c];
    } else {
      double mn = 0.0, mx = 0.0;
      if (!positions.empty()) {
        mn = mx = positions[0][c];
        for (const auto& x : positions) {
          mn = std::min(mn, x[c]);
          mx = std::max(mx, x[c]);
        }
      }
      lo[c] = mn;
      extent = std::max(mx - mn, cutoff);
    }
    // Cap the count so that a very dilute column does not allocate a huge empty grid.
    n[c] = std::clamp(static_cast<int>(std::floor(extent / cutoff)), 1, 1 << 10);
    width[c] = extent / n[c];
  }
  n_cells_ = n[0] * n[1] * n[2];
  std::vector<Eigen::Vector3d> wrapped(positions.size());
  double largest = 0.0;  // coordinate or period: what the wrapped positions' rounding scales with
  for (int c = 0; c < 3; ++c)
    if (box.periodic(c)) largest = std::max(largest, box.length[c]);
  auto cell_of = [&](const Eigen::Vector3d& w) {
    std::array<int, 3> g{};
    for (int c = 0; c < 3; ++c)
      g[c] = std::clamp(static_cast<int>(std::floor((w[c] - lo[c]) / width[c])), 0, n[c] - 1);
    return (g[2] * n[1] + g[1]) * n[0] + g[0];
  };

  std::vector<int> cell(positions.size());
  start_.assign(n_cells_ + 1, 0);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    wrapped[i] = box.wrap(positions[i]);
    largest = std::max(largest, positions[i].cwiseAbs().maxCoeff());
    cell[i] = cell_of(wrapped[i]);
    ++start_[cell[i] + 1];
  }
  for (int c = 0; c < n_cells_; ++c) start_[c + 1] += start_[c];
  sorted_.resize(positions.size());
  packed_.resize(positions.size());
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < positions.size(); ++i) {
    packed_[fill[cell[i]]] = wrapped[i];
    sorted_[fill[cell[i]]++] = static_cast<int>(i);
  }
  screened_ = true;
  for (int c = 0; c < 3; ++c) screened_ = screened_ && (!box.periodic(c) || n[c] >= 3);
  const double screen = cutoff * (1.0 + 1e-6) + 1e-12 * largest;
  screen2_ = screen * screen;
  for (int code = 0; code < 27; ++code)
    for (int c = 0, m = code; c < 3; ++c, m /= 3)
      shift_[code][c] = (m % 3 - 1) * (box.periodic(c) ? box.length[c] : 0.0);

  // Neighbour lists for the occupied cells only: a dilute sediment has far more cells than spheres.
  neighbours_.clear();
  neighbour_shift_.clear();
  neighbour_start_.assign(1, 0);
  occupied_.clear();
  for (int cell_index = 0; cell_index < n_cells_; ++cell_index) {
    if (start_[cell_index] == start_[cell_index + 1]) continue;
    occupied_.push_back(cell_index);
    const std::array<int, 3> g{cell_index % n[0], (cell_index / n[0]) % n[1], cell_index / (n[0] * n[1])};
    std::array<int, 27> list{};  // cell * 32 + the shift's code, to sort by cell
    int count = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          std::array<int, 3> h{g[0] + dx, g[1] + dy, g[2] + dz};
          std::array<int, 3> across{0, 0, 0};  // -1: the cell lies a period below; +1: above
          bool inside = true;
          for (int c = 0; c < 3; ++c) {
            if (h[c] >= 0 && h[c] < n[c]) continue;
            if (!box.periodic(c)) {
              inside = false;
            } else if (h[c] < 0) {
              h[c] += n[c];
              across[c] = -1;
            } else {
              h[c] -= n[c];
              across[c] = 1;
            }
          }
          const int code = (across[0] + 1) + 3 * (across[1] + 1) + 9 * (across[2] + 1);
          if (inside) list[count++] = ((h[2] * n[1] + h[1]) * n[0] + h[0]) * 32 + code;
        }
    // Few cells along a periodic axis make offsets alias one cell: keep each once (and screen none).
    std::sort(list.begin(), list.begin() + count);
    const int distinct = static_cast<int>(
        std::unique(list.begin(), list.begin() + count, [](int p, int q) { return p / 32 == q / 32; }) -
        list.begin());
    for (int k = 0; k < distinct; ++k) {
      neighbours_.push_back(list[k] / 32);
      neighbour_shift_.push_back(static_cast<std::int8_t>(list[k] % 32));
    }
    neighbour_start_.push_back(static_cast<int>(neighbours_.size()));
  }
}

std::vector<std::pair<int, int>> CellList::sorted_pairs() const {
  std::vector<std::pair<int, int>> found;
  for_each_pair([&](int i, int j, const Eigen::Vector3d&) { found.emplace_back(i, j); });
  // Two stable counting sorts, by j and then by i, instead of a comparison sort: the same order
  // in O(pairs + spheres) (std::sort was a quarter of a Verlet-list rebuild, `perf`).
  const int n = static_cast<int>(positions_->size());
  std::vector<std::pair<int, int>> by_j(found.size()), sorted(found.size());
  auto counting_sort = [n](const std::vector<std::pair<int, int>>& in, std::vector<std::pair<int, int>>& out,
                           auto key) {
    std::vector<int> next(n + 1, 0);
    for (const auto& p : in) ++next[key(p) + 1];
    for (int k = 0; k < n; ++k) next[k + 1] += next[k];
    for (const auto& p : in) out[next[key(p)]++] = p;
  };
  counting_sort(found, by_j, [](const std::pair<int, int>& p) { return p.second; });
  counting_sort(by_j, sorted, [](const std::pair<int, int>& p) { return p.first; });
  return sorted;
}

}  // namespace oedo
