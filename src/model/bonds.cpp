#include "oedo/model/bonds.hpp"

#include <atomic>
#include <stdexcept>

namespace oedo {

BondList::BondList(int n_spheres, int pins_per_sphere)
    : pins_per_sphere_(pins_per_sphere),
      owner_(static_cast<std::size_t>(n_spheres) * pins_per_sphere, -1) {}

void BondList::changed() {
  static std::atomic<std::uint64_t> last{0};
  version_ = ++last;
}

void BondList::add(const Bond& b) {
  if (b.i == b.j) throw std::logic_error("a bond must join two different spheres");
  if (!pin_free(b.i, b.p) || !pin_free(b.j, b.q)) throw std::logic_error("bond on an occupied pin");
  owner_[index(b.i, b.p)] = size();
  owner_[index(b.j, b.q)] = size();
  bonds_.push_back(b);
  changed();
}

void BondList::remove_if_flagged(const std::vector<char>& flagged) {
  std::vector<Bond> kept;
  kept.reserve(bonds_.size());
  for (std::size_t n = 0; n < bonds_.size(); ++n)
    if (!flagged[n]) kept.push_back(bonds_[n]);
  clear();
  for (const Bond& b : kept) add(b);
}

void BondList::clear() {
  for (const Bond& b : bonds_) {
    owner_[index(b.i, b.p)] = -1;
    owner_[index(b.j, b.q)] = -1;
  }
  bonds_.clear();
  changed();
}

std::vector<int> BondList::count_per_sphere(int n_spheres) const {
  std::vector<int> count(n_spheres, 0);
  for (const Bond& b : bonds_) {
    ++count[b.i];
    ++count[b.j];
  }
  return count;
}

}  // namespace oedo
