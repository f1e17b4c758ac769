#pragma once
// Deterministic threading for the energy terms: the work list is cut into one contiguous chunk per
// thread, each chunk assembles into its own Assembly, and the chunks are merged in chunk order.
// Results depend on the thread count (the order of the floating-point sums does), never on
// scheduling; one thread runs the kernel straight into the caller's assembly, as before threads.
#include <vector>

#include "oedo/energy/assembly.hpp"

namespace oedo {

/// body(begin, end, assembly, partial) handles items [begin, end); split(k) moves a cut point k to
/// where a chunk may start (for bonds: the first bond of a pair). Partials are returned in order.
template <class Partial, class Split, class Body>
std::vector<Partial> run_in_chunks(int threads, std::size_t items, Assembly& out, Split split, Body body) {
  if (threads <= 1 || items < 2 * static_cast<std::size_t>(threads)) {
    std::vector<Partial> one(1);
    body(std::size_t{0}, items, out, one[0]);
    return one;
  }
  std::vector<std::size_t> cut(threads + 1, items);
  cut[0] = 0;
  for (int t = 1; t < threads; ++t) cut[t] = std::max(cut[t - 1], split(items * t / threads));
  std::vector<Partial> partial(threads);
  std::vector<Assembly> local(threads, Assembly(0, Need::value));
  // Each thread works on its own stack copies and stores them once at the end: the elements of
  // `partial` and `local` share cache lines, and a kernel that adds to them per bond (an energy
  // sum, a triplet vector's end pointer) made two threads slower than one.
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int t = 0; t < threads; ++t) {
    Assembly mine(static_cast<int>(out.gradient.size()), out.need);
    Partial sum{};
    body(cut[t], cut[t + 1], mine, sum);
    local[t] = std::move(mine);
    partial[t] = sum;
  }
  for (int t = 0; t < threads; ++t) out.merge(std::move(local[t]));
  return partial;
}

}  // namespace oedo
