// Soft core between overlapping spheres (paper Sec. II D). A central pair force touches only the
// two translations (and the box strain), so the pair's derivatives go straight into 3x3 blocks:
// the 13-variable stencil of pair_chain_rule, mostly zeros here, cost more than the physics.
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "oedo/energy/chunks.hpp"
#include "oedo/energy/compensated_sum.hpp"
#include "oedo/energy/core_law.hpp"
#include "oedo/energy/pair_stencil.hpp"
#include "oedo/energy/terms.hpp"
#include "oedo/model/cell_list.hpp"

namespace oedo {
namespace {

/// max(a, b) as one instruction: for a conditional GCC emits a branch, which is what a caller
/// of this wants to avoid. (a, b) = (NaN, x) gives x, as maxsd does.
inline double branchless_max(double a, double b) {
#if defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(a), _mm_set_sd(b)));
#else
  return a > b ? a : b;
#endif
}

struct CorePair {
  const DofMap& dofs;
  const Model& model;
  Assembly& out;
  const Eigen::Matrix3d& strain;
  CoreResult result;
  CompensatedSum energy;  ///< result.energy is set from it by finished()

  CoreResult finished() {
    result.energy = energy.value();
    return result;
  }

  // Inlined into the candidate loop: as a call it saved and restored six registers and a
  // 440-byte frame per contact, and the gradient cost 1.3x more (bench/README.md, session 20).
  [[gnu::always_inline]] void operator()(int i, int j, const Eigen::Vector3d& c) {
    const double r = c.norm(), delta = 2.0 * model.a - r;
    const ScalarLaw law = core_law(delta, model);
    energy.add(law.value);
    result.max_overlap = std::max(result.max_overlap, delta);
    ++result.contacts;
    if (out.need == Need::value || !std::isfinite(law.value)) return;

    // e(r) = psi(2a - r): de/dr = -psi', d2e/dr2 = psi''; b = x_j - x_i (+ strain eps E c).
    const Eigen::Vector3d n = c / r;
    const Eigen::Vector3d g = -law.d1 * n;
    const int ti = dofs.translation[i], tj = dofs.translation[j], ts = dofs.box_strain;
    out.add_vector(ti, -g);
    out.add_vector(tj, g);
    if (ts < 0 && out.need != Need::hessian) return;  // no strain product (a call per contact) to compute
    const Eigen::Vector3d ec = strain * c;
    if (ts >= 0) out.add_gradient(ts, g.dot(ec));
    if (out.need != Need::hessian) return;

    const Eigen::Matrix3d nn = n * n.transpose();
    const Eigen::Matrix3d h = law.d2 * nn - law.d1 / r * (Eigen::Matrix3d::Identity() - nn);
    out.add_block(ti, ti, h);
    out.add_block(ti, tj, -h);
    out.add_block(tj, ti, -h);
    out.add_block(tj, tj, h);
    if (ts < 0) return;
    const Eigen::Vector3d column = h * ec + strain * g;  // d2e / (dx_j deps); minus for x_i
    out.add_column(ti, ts, -column);
    out.add_column(tj, ts, column);
    out.add_entry(ts, ts, ec.dot(h * ec) + g.dot(ec));
  }
};

}  // namespace

CoreResult add_core_energy(const State& state, const DofMap& dofs, const Model& model, Assembly& out,
                           const std::vector<CandidatePair>* candidates, int threads, CoreLoop loop) {
  const Eigen::Matrix3d strain = strain_generator(dofs.box_mode);
  if (!candidates) {
    CorePair pair{dofs, model, out, strain, {}, {}};
    CellList(state.box, state.position, 2.0 * model.a).for_each_pair(pair);
    return pair.finished();
  }
  const double contact2 = 4.0 * model.a * model.a;
  const MinimumImage image(state.box);
  struct Part {
    CoreResult result;
    CompensatedSum energy;
  };
  // Plain pointers, captured by value: through references the compiler reloaded both vectors' data
  // pointers at every candidate, since the assembly's stores might have moved them.
  const CandidatePair* const pairs = candidates->data();
  const Eigen::Vector3d* const x = state.position.data();
  auto chunk = [&, pairs, x](std::size_t begin, std::size_t end, Assembly& into, Part& part) {
    CorePair pair{dofs, model, into, strain, {}, {}};
    for (std::size_t k = begin; k < end; ++k) {
      const Eigen::Vector3d c = pairs[k].separation(image, x);
      if (c.squaredNorm() < contact2) pair(pairs[k].i, pairs[k].j, c);
    }
    part = {pair.result, pair.energy};
  };
  // The same sums as CorePair's, for a value or gradient without box strain (every L-BFGS
  // evaluation): with locals for the law, the sums and the data pointers, nothing goes through
  // memory that the gradient's stores could alias.
  //
  // Branchless: without the branch on contact, every candidate goes through the law, those apart
  // at zero overlap, so they add exact zeros to the sums (the same bits, up to the sign of a zero).
  // Whether a candidate touches is close to a coin toss (about 60 % do near jamming), and once a
  // list is too long for the branch predictor to learn its pattern from one evaluation to the
  // next, each mispredicted branch costs more than the arithmetic it skips: on a final state at
  // N = 16000 (84000 candidates) the branching loop took 2.4x longer per candidate than at 4000
  // (21000), whose pattern the predictor had learned (bench/README.md, session 25).
  auto plain_chunk = [&, pairs, x]<bool branchless>(std::size_t begin, std::size_t end, Assembly& into,
                                                     Part& part) {
    const int* const translation = dofs.translation.data();
    double* const gradient = into.need == Need::value ? nullptr : into.gradient.data();
    const double diameter = 2.0 * model.a, k_c = model.k_c;
    const bool barrier = model.hard_limit;
    CompensatedSum sum;
    double max_overlap = 0.0;
    int contacts = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const Eigen::Vector3d c = pairs[k].separation(image, x);
      const double r2 = c.squaredNorm();
      if constexpr (!branchless) {
        if (!(r2 < contact2)) continue;
      }
      contacts += r2 < contact2;
      const double r = std::sqrt(r2), delta = diameter - r;
      ScalarLaw law;
      if constexpr (branchless) {
        // maxsd, not std::max or a conditional, which GCC compiles to the very branch avoided here.
        const double overlap = branchless_max(delta, 0.0);
        max_overlap = branchless_max(max_overlap, delta);
        law = {0.5 * k_c * overlap * overlap, k_c * overlap, 0.0};
        if (barrier && overlap > model.barrier_onset) law = core_law(overlap, model);  // rare: predicted
      } else {
        law = core_law(delta, model);
        max_overlap = std::max(max_overlap, delta);
      }
      sum.add(law.value);
      if (!gradient || !std::isfinite(law.value)) continue;
      const Eigen::Vector3d g = -law.d1 * (c / r);
      const int ti = translation[pairs[k].i], tj = translation[pairs[k].j];
      if (ti >= 0) Eigen::Map<Eigen::Vector3d>(gradient + ti) -= g;
      if (tj >= 0) Eigen::Map<Eigen::Vector3d>(gradient + tj) += g;
    }
    part.result.max_overlap = max_overlap;
    part.result.contacts = contacts;
    part.energy = sum;
  };
  const auto branching_chunk = [&](std::size_t begin, std::size_t end, Assembly& into, Part& part) {
    plain_chunk.template operator()<false>(begin, end, into, part);
  };
  const auto branchless_chunk = [&](std::size_t begin, std::size_t end, Assembly& into, Part& part) {
    plain_chunk.template operator()<true>(begin, end, into, part);
  };
  const bool plain = out.need != Need::hessian && dofs.box_strain < 0;
  CoreResult result;
  CompensatedSum energy;
  const auto anywhere = [](std::size_t k) { return k; };  // a chunk may start at any candidate
  const bool branchless = loop == CoreLoop::branchless;
  auto parts = !plain       ? run_in_chunks<Part>(threads, candidates->size(), out, anywhere, chunk)
               : branchless ? run_in_chunks<Part>(threads, candidates->size(), out, anywhere, branchless_chunk)
                            : run_in_chunks<Part>(threads, candidates->size(), out, anywhere, branching_chunk);
  for (const Part& part : parts) {
    energy.add(part.energy);
    result.max_overlap = std::max(result.max_overlap, part.result.max_overlap);
    result.contacts += part.result.contacts;
  }
  result.energy = energy.value();
  return result;
}

}  // namespace oedo
