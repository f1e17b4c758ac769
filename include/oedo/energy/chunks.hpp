#pragma once
// Deterministic threading for the energy terms: the work list is cut into one contiguous chunk per
// thread, the first assembles into the caller's Assembly and each other one into its own, and the
// chunks are merged in chunk order.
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
  // The first chunk goes straight into the caller's assembly, whose triplet storage the Enthalpy
  // reserved for the whole evaluation; the others reserve their share of it. Assembled apart and
  // merged into an empty one, the first chunk's vector replaced that storage, and every chunk's grew
  // by doubling: at N = 8000 two threads took longer over the Hessian than one (bench/README.md).
  const std::size_t share = out.need == Need::hessian ? (out.triplets.capacity() - out.triplets.size()) / threads : 0;
  const int n_dofs = static_cast<int>(out.gradient.size());  // read here: the first chunk writes `out`
  // Each other thread works on its own stack copies and stores them once at the end: the elements
  // of `partial` and `local` share cache lines, and a kernel that adds to them per bond (an energy
  // sum, a triplet vector's end pointer) made two threads slower than one.
#pragma omp parallel for schedule(static, 1) num_threads(threads)
  for (int t = 0; t < threads; ++t) {
    Partial sum{};
    if (t == 0) {
      body(cut[0], cut[1], out, sum);
    } else {
      Assembly mine(n_dofs, out.need);
      mine.triplets.reserve(share);
      body(cut[t], cut[t + 1], mine, sum);
      local[t] = std::move(mine);
    }
    partial[t] = sum;
  }
  for (int t = 1; t < threads; ++t) out.merge(std::move(local[t]));
  return partial;
}

}  // namespace oedo
