#pragma once
// Bond topology: which pin of which sphere is tied to which, with each pin holding at most one.
#include <array>
#include <cstdint>
#include <vector>

namespace oedo {

struct Bond {
  int i, p;  ///< sphere i, pin p (index into that sphere's pins)
  int j, q;  ///< sphere j, pin q
  /// The periodic image of j the bond holds: its partner sits at x_j + image * L. Fixed at creation
  /// (positions are never wrapped), so a bond stretched past half a box never jumps to another image.
  std::array<int, 3> image{0, 0, 0};
  friend bool operator==(const Bond&, const Bond&) = default;
};

/// Bonds plus a pin-occupancy table, kept consistent by add/remove.
class BondList {
 public:
  BondList() = default;
  BondList(int n_spheres, int pins_per_sphere);

  const std::vector<Bond>& bonds() const { return bonds_; }
  int size() const { return static_cast<int>(bonds_.size()); }
  bool pin_free(int sphere, int pin) const { return owner_[index(sphere, pin)] < 0; }
  int pins_per_sphere() const { return pins_per_sphere_; }
  /// Changes at every add, remove or clear, to a value no list has had before; copies keep it. Two
  /// lists with the same version hold the same bonds, so a cache can compare this one number.
  std::uint64_t version() const { return version_; }

  /// Adds a bond; both pins must be free and the spheres distinct.
  void add(const Bond& b);
  /// Removes the bonds whose flag is set; keeps the order of the rest.
  void remove_if_flagged(const std::vector<char>& flagged);
  void clear();

  /// Number of bonds held by each sphere.
  std::vector<int> count_per_sphere(int n_spheres) const;

 private:
  std::size_t index(int sphere, int pin) const {
    return static_cast<std::size_t>(sphere) * pins_per_sphere_ + pin;
  }
  void changed();

  int pins_per_sphere_ = 0;
  std::uint64_t version_ = 0;  ///< 0: no bond was ever added (the list is empty)
  std::vector<Bond> bonds_;
  std::vector<int> owner_;  ///< bond index holding each pin, -1 if free
};

}  // namespace oedo
