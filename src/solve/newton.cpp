// Sparse trust-region Newton (see newton.hpp): each iteration pins the global translations, shifts
// (H + mu D) p = -g until positive definite and cuts p to the trust radius, fitting the shift to
// the radius once a cut step is refused (CHOLMOD, symbolic analysis kept while the pattern holds),
// halves trials past the hard limit and accepts by actual / predicted decrease.
// A converged point is certified from its Hessian's inertia, or left along negative curvature.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "barrier_duals.hpp"
#include "certification.hpp"
#include "cholmod_wrap.hpp"
#include "roundoff_floor.hpp"
#include "shift_speculation.hpp"
#include "shifted_cg.hpp"
#include "oedo/solve/blas_library.hpp"
#include "oedo/solve/newton.hpp"
#include "oedo/solve/residual.hpp"

namespace oedo {
namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string dof_name(const DofMap& dofs, int k) {
  static const char* axis[] = {"x", "y", "z"};
  for (std::size_t i = 0; i < dofs.translation.size(); ++i) {
    if (k >= dofs.translation[i] && k < dofs.translation[i] + 3)
      return fmt::format("sphere {} translation {}", i, axis[k - dofs.translation[i]]);
    if (dofs.rotation[i] >= 0 && k >= dofs.rotation[i] && k < dofs.rotation[i] + 3)
      return fmt::format("sphere {} rotation {}", i, axis[k - dofs.rotation[i]]);
  }
  if (k == dofs.wall_bottom) return "bottom wall";
  if (k == dofs.wall_top) return "top wall";
  if (k == dofs.box_strain) return "box strain";
  return fmt::format("dof {}", k);
}

/// Where the state holds a non-finite number, or "".
std::string non_finite_state(const State& s) {
  for (int i = 0; i < s.size(); ++i) {
    if (!s.position[i].allFinite()) return fmt::format("position of sphere {}", i);
    if (i < static_cast<int>(s.orientation.size()) && !s.orientation[i].coeffs().allFinite())
      return fmt::format("orientation of sphere {}", i);
  }
  if (!std::isfinite(s.walls.bottom) || !std::isfinite(s.walls.top)) return "wall heights";
  if (!s.box.length.allFinite()) return "box lengths";
  return {};
}

/// Where an evaluation holds NaN (or an infinity other than the core's hard limit), or "".
std::string non_finite(const Evaluation& ev, const DofMap& dofs) {
  if (!std::isfinite(ev.energy.bonds)) return "bond energy";
  if (!std::isfinite(ev.energy.load)) return "load energy";
  if (std::isnan(ev.energy.core)) return "core energy";
  if (std::isnan(ev.energy.walls)) return "wall energy";
  if (!ev.feasible) return {};  // +inf core or wall energy: past the hard limit, derivatives unused
  for (Eigen::Index k = 0; k < ev.gradient.size(); ++k)
    if (!std::isfinite(ev.gradient[k])) return "gradient at " + dof_name(dofs, static_cast<int>(k));
  for (const auto& t : ev.triplets)
    if (!std::isfinite(t.value()))
      return fmt::format("Hessian entry ({}, {})", dof_name(dofs, t.row()), dof_name(dofs, t.col()));
  return {};
}

double energy_magnitude(const EnergyParts& e) {
  return std::abs(e.bonds) + std::abs(e.core) + std::abs(e.walls) + std::abs(e.load);
}

/// Length of a unit move of each dof: 1 (sphere, wall), a (rotation), the strained box length.
Eigen::VectorXd dof_lengths(const State& s, const DofMap& dofs, double a) {
  Eigen::VectorXd len = Eigen::VectorXd::Ones(dofs.size);
  for (int r : dofs.rotation)
    if (r >= 0) len.segment<3>(r).setConstant(a);
  if (dofs.box_strain >= 0)
    len[dofs.box_strain] = dofs.box_mode == BoxMode::iso ? s.box.length.maxCoeff() : s.box.length.z();
  return len;
}

double step_length(const Eigen::VectorXd& p, const Eigen::VectorXd& len) {
  return p.size() > 0 ? p.cwiseAbs().cwiseProduct(len).maxCoeff() : 0.0;
}

/// Pins, on each axis, the translation of the sphere stiffest along it: this removes the exact
/// zero mode of a rigid translation of everything (walls included) without touching rattlers.
std::vector<char> pin_translations(const Eigen::SparseMatrix<double>& h, const DofMap& dofs) {
  std::vector<char> pinned(dofs.size, 0);
  if (dofs.translation.empty()) return pinned;
  for (int c = 0; c < 3; ++c) {
    int best = dofs.translation[0] + c;
    double stiffest = -1.0;
    for (int t : dofs.translation) {
      const double d = h.coeff(t + c, t + c);
      if (d > stiffest) {
        stiffest = d;
        best = t + c;
      }
    }
    pinned[best] = 1;
  }
  return pinned;
}

/// Marquardt's metric D_ii = max(|H_ii|, floor kappa m_i), kappa the median stiffness per m_i.
Eigen::VectorXd marquardt_diagonal(const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& len,
                                   const std::vector<char>& pinned, double floor, double fallback) {
  const int n = static_cast<int>(h.rows());
  Eigen::VectorXd diag(n);
  std::vector<double> per_metric;
  for (int k = 0; k < n; ++k) {
    diag[k] = std::abs(h.coeff(k, k));
    if (!pinned[k] && diag[k] > 0.0) per_metric.push_back(diag[k] / (len[k] * len[k]));
  }
  double kappa = fallback;
  if (!per_metric.empty()) {
    auto mid = per_metric.begin() + per_metric.size() / 2;
    std::nth_element(per_metric.begin(), mid, per_metric.end());
    kappa = *mid;
  }
  for (int k = 0; k < n; ++k) diag[k] = std::max(diag[k], floor * kappa * len[k] * len[k]);
  return diag;
}

bool same_pattern(const Eigen::SparseMatrix<double>& a, const Eigen::SparseMatrix<double>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.nonZeros() != b.nonZeros()) return false;
  return std::equal(a.outerIndexPtr(), a.outerIndexPtr() + a.outerSize() + 1, b.outerIndexPtr()) &&
         std::equal(a.innerIndexPtr(), a.innerIndexPtr() + a.nonZeros(), b.innerIndexPtr());
}

/// Copies what apply_step moves. Trials need nothing else, and the pins and bonds of a state
/// run to megabytes.
void copy_configuration(const State& from, State& to) {
  to.position = from.position;
  to.orientation = from.orientation;
  to.walls = from.walls;
  to.box = from.box;
}

/// Factorizations per attempt spent fitting the step to the trust radius (more only while no
/// positive definite shift has been found).
constexpr int kShiftTrials = 8;

/// An accepted step halved below this fraction (ten halvings) sets the trust radius (Solver::take).
constexpr double kCreepFraction = 1.0 / 1024.0;

class Solver {
 public:
  Solver(State& state, const DofMap& dofs, const Enthalpy& enthalpy, const NewtonOptions& options)
      : state_(state), dofs_(dofs), enthalpy_(enthalpy), model_(enthalpy.model()), opt_(options),
        n_(dofs.size), group_(dofs.groups()), common_(true), matrix_(common_.get()), factor_(common_.get()) {
    if (opt_.speculative_shifts && enthalpy.threads() >= 2 && opt_.linear != NewtonLinear::cg &&
        blas_allows_concurrent_calls())
      speculation_ = std::make_unique<detail::ShiftSpeculation>();
    // The speculation's spare factorizations are CHOLMOD's: the taken ones must have the same bits.
    factor_.use_own_numeric(speculation_ ? 0 : opt_.factorization_threads);
    matrix_.set_threads(speculation_ ? 1 : opt_.factorization_threads);
  }

  MinimizeSummary run();
  NewtonStatistics statistics;

 private:
  struct Outcome {
    bool done = false;
    Termination termination = Termination::failure;
    std::string message;
  };

  bool evaluate(const State& s, Need need, Evaluation& ev, std::string& error);
  Residual residual(const State& s, const Evaluation& ev) const {
    return measure_residual(ev.gradient, dofs_, residual_scales(s, model_, enthalpy_.pressure()));
  }
  struct System {
    Eigen::SparseMatrix<double> h;
    std::vector<char> pinned;
    Eigen::VectorXd len, diag, rhs;
  };
  struct Trial {
    /// unresolved: judged by the residual, the predicted decrease being under the enthalpy's round-off
    bool ok = false, feasible = false, unresolved = false;
    double t = 1.0, rho = 1.0;
    Evaluation ev;
  };
  Outcome newton_step();
  InertiaCount inertia_count() const { return opt_.count_zero_modes ? InertiaCount::all : InertiaCount::negative; }
  /// The largest ratio, over dofs, of a residual to tolerance plus its round-off floor (newton.hpp):
  /// <= 1 when the state is as converged as double precision allows. Sets res_.floor and res_.floor_ratio.
  double roundoff_floor_ratio();
  /// At a stall: measures the rounding of the gradient (NewtonOptions::noise_shifts), once; true if
  /// it now enters the floor.
  bool measure_floor();
  /// The measurement happened and entered the floor (a scene periodic sideways).
  bool has_measured_floor() const { return measured_floor_.size() == n_; }
  /// max over dofs of |relative residual| / (tolerance + round-off floor) at s (ev with its Hessian).
  double floor_ratio(const State& s, const Evaluation& ev, double* largest_floor = nullptr) const;
  Outcome try_direction(const System& sys, const Eigen::VectorXd& p, Trial& out);
  Outcome take(Trial&& trial, double length, const Eigen::VectorXd& step);
  /// fit_radius = false: the first positive definite shift from a quarter of the last one, its step
  /// cut to the radius (one factorization while the shift still works); true: the shift whose step
  /// fits the radius, which turns the step towards steepest descent as the radius shrinks.
  Outcome choose_step(const System& sys, bool fit_radius, Eigen::VectorXd& p, double& length);
  bool escape_saddle(const Eigen::VectorXd& direction);
  double shift_for_length(const Eigen::VectorXd& p, const System& sys, double mu, double length, double target);
  enum class Solve { ok, not_positive_definite, skipped, failed };
  /// x = (H + mu D)^-1 rhs on sys's unpinned dofs (NewtonOptions::linear: a factorization or CG).
  /// `refactor` false: the same matrix as the last solve, by the same route (CHOLMOD: its
  /// factorization again; the automatic choice skips it after a capped CG solve). `if_not_pd`: the
  /// shift the caller tries next should this one not be positive definite (0: none), which a
  /// second thread factorizes meanwhile (ShiftSpeculation).
  Solve solve_shifted(const System& sys, double mu, const Eigen::VectorXd& rhs, bool refactor, Eigen::VectorXd& x,
                      std::string& error, double if_not_pd = 0.0);
  /// Whether the symbolic analysis is needed: for CHOLMOD, and for the automatic choice's cap and
  /// its fall-back.
  bool analyses() const { return opt_.linear != NewtonLinear::cg; }
  /// After an analysis: the CG iterations that cost about one factorization of this pattern.
  void set_cg_cap(const Eigen::SparseMatrix<double>& h);
  /// Where the solver analyses (analyses()): a new symbolic analysis if h's pattern outgrew the
  /// matrix's, and the CG cap that goes with it. False if the analysis failed.
  bool analyze_if_new_pattern(const Eigen::SparseMatrix<double>& h);
  /// trial_ = state_ + step, evaluated (false on a non-finite or throwing evaluation).
  bool try_step(const Eigen::VectorXd& step, Need need, Evaluation& ev, std::string& error);
  /// step: the Newton step of which the accepted trial took a fraction (nullptr: a saddle escape).
  void accept(Evaluation&& ev, const Eigen::VectorXd* step);
  /// The Hessian a step is computed from: ev's upper triangle plus, when they are on, the barrier
  /// duals' curvature at `contacts` (those of the state the step starts from). The correction's
  /// triplets are appended to ev's and removed again: a copy cost 10 % of an iteration on the main
  /// job's sediment.
  Eigen::SparseMatrix<double> step_hessian(Evaluation& ev, const std::vector<BarrierContact>& contacts) const;
  /// The barrier duals start over at state_ (estimates = the present forces).
  void restart_duals();
  /// The inertia of the final Hessian h (hessian_inertia's, direction included); at a minimum whose
  /// zero modes are not counted, from one factorization on Newton's own analysed pattern.
  Inertia inertia_of(const Eigen::SparseMatrix<double>& h, Eigen::VectorXd* direction);
  void reserve_near_contacts();
  MinimizeSummary finish(Termination t, std::string message, bool certify);

  State& state_;
  const DofMap& dofs_;
  const Enthalpy& enthalpy_;
  const Model& model_;
  const NewtonOptions& opt_;
  const int n_;
  const std::vector<int> group_;
  detail::CholmodCommon common_;
  detail::UpperBlockMatrix matrix_;
  detail::CholmodFactor factor_;
  /// With two threads and a BLAS that allows it, the next shift factorized beside each one tried.
  std::unique_ptr<detail::ShiftSpeculation> speculation_;
  detail::CholmodFactor* solved_by_ = &factor_;  ///< the factor of the last successful factorization
  std::vector<std::pair<int, int>> reserved_;  ///< pattern blocks of the near contacts (pattern_margin)
  detail::BarrierDuals duals_{NewtonOptions::kBarrierDualSpread};
  std::vector<BarrierContact> barrier_;  ///< state_'s barrier contacts (with barrier_duals)

  State trial_;  ///< the trial configuration (same pins and bonds as state_)
  Evaluation ev_;
  Residual res_;
  Eigen::VectorXd measured_floor_;  ///< noise_factor times the measured rounding, once measured
  bool floor_measured_ = false;
  double mu_ = 0.0, radius_ = 0.0;
  bool cg_now_ = opt_.linear != NewtonLinear::cholmod;  ///< the next solve by CG (automatic: until its cap)
  bool last_by_cg_ = false;
  int cg_cap_ = opt_.cg_max_iterations;
  int capped_in_a_row_ = 0;
  int iterations_ = 0, evaluations_ = 0;
  double t0_ = cpu_seconds();
  Inertia inertia_;
};

bool Solver::evaluate(const State& s, Need need, Evaluation& ev, std::string& error) {
  try {
    ev = enthalpy_.evaluate(s, dofs_, need);
  } catch (const std::exception& e) {
    error = fmt::format("the enthalpy evaluation threw: {}", e.what());
    return false;
  }
  ++evaluations_;
  const std::string bad = non_finite(ev, dofs_);
  if (!bad.empty()) {
    error = "non-finite " + bad;
    return false;
  }
  return true;
}

bool Solver::try_step(const Eigen::VectorXd& step, Need need, Evaluation& ev, std::string& error) {
  copy_configuration(state_, trial_);
  apply_step(trial_, dofs_, step);
  return evaluate(trial_, need, ev, error);
}

void Solver::reserve_near_contacts() {
  const NearContacts near = enthalpy_.near_contacts(state_, opt_.pattern_margin);
  auto block = [&](int dof_a, int dof_b) {
    if (dof_a >= 0 && dof_b >= 0) reserved_.emplace_back(group_[dof_a], group_[dof_b]);
  };
  for (const auto& [i, j] : near.pairs) {
    block(dofs_.translation[i], dofs_.translation[j]);
    block(dofs_.translation[i], dofs_.box_strain);
    block(dofs_.translation[j], dofs_.box_strain);
  }
  for (int i : near.bottom) block(dofs_.translation[i], dofs_.wall_bottom);
  for (int i : near.top) block(dofs_.translation[i], dofs_.wall_top);
}

void Solver::accept(Evaluation&& ev, const Eigen::VectorXd* step) {
  std::swap(state_.position, trial_.position);
  std::swap(state_.orientation, trial_.orientation);
  std::swap(state_.walls, trial_.walls);
  std::swap(state_.box, trial_.box);
  enthalpy_.recycle(std::move(ev_));
  ev_ = std::move(ev);
  ++iterations_;
  if (opt_.barrier_duals) {
    if (step) {
      barrier_ = enthalpy_.barrier_contacts(state_, dofs_);
      duals_.advance(*step, barrier_);
    } else {
      restart_duals();
    }
  }
  if (opt_.on_accept) opt_.on_accept(state_, ev_);
}

void Solver::restart_duals() {
  barrier_ = enthalpy_.barrier_contacts(state_, dofs_);
  duals_.reset(barrier_);
}

Eigen::SparseMatrix<double> Solver::step_hessian(Evaluation& ev, const std::vector<BarrierContact>& contacts) const {
  const std::size_t own = ev.triplets.size();
  if (opt_.barrier_duals) duals_.add_correction(contacts, ev.triplets);
  Eigen::SparseMatrix<double> h = detail::upper_from_triplets(ev.triplets, n_, enthalpy_.threads());
  ev.triplets.resize(own);
  return h;
}

Inertia Solver::inertia_of(const Eigen::SparseMatrix<double>& h, Eigen::VectorXd* direction) {
  const std::vector<char> pinned = pin_translations(h, dofs_);
  // hessian_inertia analyses the pattern afresh, which cost more than the factorization itself:
  // at N = 8000 a certification took 0.66 s against 0.28 s for a Newton factorization. Newton's
  // pattern holds h's (or grows to), and its analysis is done, so the usual outcomes cost one or two
  // factorizations here; anything else goes to hessian_inertia. S H S - shift I goes first: where
  // it exists there is no eigenvalue below +shift, so the minimum is certified and its zero modes
  // are counted (the pinned ones alone) at once, which saves the caller that defers the count
  // (equilibrate) its own analysis and factorizations at the usual minimum.
  if (inertia_count() == InertiaCount::negative) {
    bool analyzed = factor_.analyzed();
    if (matrix_.update_pattern(h, group_, reserved_)) {
      ++statistics.analyses;
      analyzed = factor_.analyze(matrix_.get());
    }
    if (analyzed) {
      const Eigen::VectorXd scale = detail::inertia_scale(h, pinned, opt_.certify_floor);
      auto positive_definite = [&](double sigma) {
        matrix_.fill(h, scale, pinned, Eigen::VectorXd::Constant(n_, sigma));
        return factor_.factorize(matrix_.get()) == detail::FactorStatus::ok;
      };
      Inertia out;
      out.negative = 0;
      if (positive_definite(-opt_.certify_shift)) {
        out.ok = true;
        out.near_zero = 0;
        out.positive = n_ - static_cast<int>(std::count(pinned.begin(), pinned.end(), char(1)));
        out.message = detail::all_counts_message(out, opt_.certify_shift);
        return out;
      }
      if (positive_definite(opt_.certify_shift)) {
        out.ok = true;
        out.message = detail::no_negative_eigenvalue_message(opt_.certify_shift);
        return out;
      }
    }
  }
  return hessian_inertia(h, opt_.certify_shift, pinned, opt_.certify_floor, direction, inertia_count());
}

Solver::Outcome Solver::newton_step() {
  System sys;
  sys.h = step_hessian(ev_, barrier_);
  sys.pinned = pin_translations(sys.h, dofs_);
  sys.len = dof_lengths(state_, dofs_, model_.a);
  sys.diag = marquardt_diagonal(sys.h, sys.len, sys.pinned, opt_.diagonal_floor,
                                model_.k_c > 0.0 ? model_.k_c : model_.k);
  if (!analyze_if_new_pattern(sys.h)) return {true, Termination::failure, "CHOLMOD symbolic analysis failed"};
  sys.rhs = -ev_.gradient;
  for (int k = 0; k < n_; ++k)
    if (sys.pinned[k]) sys.rhs[k] = 0.0;
  // Below this a step cannot move a coordinate by more than a few ulps.
  double coordinate = 1.0;
  for (const auto& x : state_.position) coordinate = std::max(coordinate, x.cwiseAbs().maxCoeff());
  bool tried_other_side = false, tried_undamped = false;
  // A cut Newton step is accepted at most iterations; once one is refused, the radius shrinks
  // and only a shift fitted to it bends the step towards the gradient (a floppy column twists
  // along the cut step's direction at every radius, and the radius collapses).
  bool fit_radius = false;

  while (true) {
    if (radius_ < 16.0 * std::numeric_limits<double>::epsilon() * coordinate)
      return {true, Termination::stalled,
              fmt::format("stalled: the trust radius fell to {:.3g} without an acceptable step (relative residual "
                          "{:.3g} > tolerance {:.3g}: the enthalpy's round-off floor, or a non-smooth point)",
                          radius_, res_.relative, opt_.tolerance)};
    Eigen::VectorXd p;
    double length = 0.0;
    if (const Outcome o = choose_step(sys, fit_radius, p, length); o.done) return o;
    Trial trial;
    if (const Outcome o = try_direction(sys, p, trial); o.done) return o;

    // A contact that opened or closed within the step (the core law is only C1 at delta = 0) makes
    // the model wrong on the far side of the kink: near a solution where contacts sit at the kink,
    // each Newton step lands on the other side and is refused, and the radius collapses. Once per
    // iteration, redo the step from here with the Hessian of the refused trial, whose contact set is
    // the one the step predicts (a semismooth Newton step: exact for a piecewise quadratic law once
    // the contact set settles).
    if (!trial.ok) ++statistics.rejected_steps;
    if (!trial.ok && !tried_other_side && trial.feasible) {
      tried_other_side = true;
      std::string error;
      if (trial.ev.gradient.size() == 0 && !evaluate(trial_, Need::hessian, trial.ev, error))
        return {true, Termination::failure, "at a trial step: " + error};
      System other;
      // The duals' correction stays the one of the state the step starts from, whose contacts
      // their estimates belong to.
      other.h = step_hessian(trial.ev, barrier_);
      if (trial.ev.contacts != ev_.contacts || trial.ev.wall_contacts != ev_.wall_contacts ||
          !same_pattern(other.h, sys.h)) {
        // Factor on the union of both patterns, so that sys still fits if this step is refused.
        const Eigen::SparseMatrix<double> both = other.h + 0.0 * sys.h;
        if (!analyze_if_new_pattern(both))
          return {true, Termination::failure, "CHOLMOD symbolic analysis failed"};
        other.pinned = sys.pinned;
        other.len = sys.len;
        other.diag = marquardt_diagonal(other.h, other.len, other.pinned, opt_.diagonal_floor,
                                        model_.k_c > 0.0 ? model_.k_c : model_.k);
        other.rhs = sys.rhs;
        Eigen::VectorXd q;
        double q_length = 0.0;
        const double mu = mu_;
        if (const Outcome o = choose_step(other, fit_radius, q, q_length); o.done) return o;
        Trial retry;
        if (const Outcome o = try_direction(other, q, retry); o.done) return o;
        if (retry.ok) {
          ++statistics.other_side_steps;
          return take(std::move(retry), q_length, q);
        }
        mu_ = mu;
      }
    }
    if (trial.ok) return take(std::move(trial), length, p);
    // A damped step the enthalpy cannot judge: try the undamped one before shrinking the radius to a
    // quarter of this one (NewtonOptions::undamped_retry).
    if (opt_.undamped_retry && trial.unresolved && !tried_undamped && !fit_radius && trial.t == 1.0 &&
        length < 0.5 * radius_ && mu_ > opt_.min_shift) {
      tried_undamped = true;
      ++statistics.undamped_retries;
      mu_ = opt_.min_shift;
      continue;
    }
    radius_ = 0.25 * std::min(radius_, trial.t * length);
    fit_radius = true;
  }
}

Solver::Outcome Solver::try_direction(const System& sys, const Eigen::VectorXd& p, Trial& out) {
  const double energy = ev_.energy.total();
  const double gp = ev_.gradient.dot(p), php = p.dot(sys.h.selfadjointView<Eigen::Upper>() * p);
  // Halve until feasible (the hard limit is an open set around the feasible current state), and
  // a few times more while the ratio is poor: a contact that closes within the step is not in H,
  // and the step up to it is still good.
  out = Trial{};
  int ratio_halvings = 0;
  std::string error;
  for (int b = 0; b <= opt_.max_backtracks; ++b, out.t *= 0.5) {
    const double t = out.t;
    if (!try_step(t * p, Need::value, out.ev, error)) return {true, Termination::failure, "at a trial step: " + error};
    if (!out.ev.feasible) {
      ++statistics.infeasible_trials;
      continue;
    }
    out.feasible = true;
    const double predicted = -(t * gp + 0.5 * t * t * php);
    const double actual = energy - out.ev.energy.total();
    const double noise = opt_.roundoff_energy * (energy_magnitude(ev_.energy) + energy_magnitude(out.ev.energy));
    if (predicted > noise) {
      out.rho = actual / predicted;
      out.ok = out.rho >= opt_.accept_ratio;
      if (out.ok || ratio_halvings++ >= opt_.ratio_backtracks) break;
      continue;
    }
    // The enthalpy cannot resolve this step: judge it by the residual instead. The largest residual
    // alone misleads near the floor, where it sits on a stiff dof whose value is rounding and moves
    // at random from step to step, so a soft dof that is not converged yet never sees a step
    // accepted (E_d/E_o = 1e4, c_core = 10: a residual 5 times its measured rounding, the trust
    // radius collapsed; bench/README.md). So a step also counts if it lowers the largest residual
    // relative to each dof's tolerance plus round-off floor.
    if (!evaluate(trial_, Need::hessian, out.ev, error))
      return {true, Termination::failure, "at a trial step: " + error};
    out.ok = actual >= -noise && (residual(trial_, out.ev).relative < res_.relative ||
                                  floor_ratio(trial_, out.ev) < floor_ratio(state_, ev_));
    out.rho = out.ok ? 1.0 : 0.0;
    out.unresolved = true;
    break;
  }
  return {};
}

Solver::Outcome Solver::take(Trial&& trial, double length, const Eigen::VectorXd& step) {
  std::string error;
  if (trial.ev.gradient.size() == 0 && !evaluate(trial_, Need::hessian, trial.ev, error))
    return {true, Termination::failure, "at an accepted step: " + error};
  accept(std::move(trial.ev), &step);
  // After a step shortened by a few halvings the radius stays: the step met a contact or the hard
  // limit, which the next Hessian holds (shrinking it too cost a third more iterations on
  // sediments). "Used the radius" means at least half of it.
  if (trial.t == 1.0 && trial.rho > 0.75 && length >= 0.5 * radius_)
    radius_ = std::min(3.0 * radius_, opt_.max_step);
  else if (trial.t == 1.0 && trial.rho < 0.25)
    radius_ = 0.25 * trial.t * length;
  else if (trial.t < kCreepFraction)
    // Halved this far to stay feasible, the step met a limit the Hessian does not hold (a periodic
    // box on the domain limit): with the radius kept, every later iteration would repeat the halvings
    // and creep along the limit (studies/extremes, bulk_bonded_iso: 20000 iterations, 49 trials each).
    radius_ = std::min(radius_, 2.0 * trial.t * length);
  return {};
}

Solver::Outcome Solver::choose_step(const System& sys, bool fit_radius, Eigen::VectorXd& p, double& length) {
  // Without fit_radius: the first positive definite shift, from a quarter of the last accepted
  // one up, so that mu falls to min_shift as H turns convex and an iteration costs one
  // factorization. Fitting every step to the radius cost 3.6 factorizations per iteration on
  // compaction steps and saved iterations only from some starts (bench/README.md).
  // With fit_radius: the smallest shift mu >= min_shift with H + mu D positive definite and
  // |p(mu)| <= radius, p(mu) = -(H + mu D)^-1 g: the Newton step where H is convex and it fits, else a step of about
  // the radius, long along negative curvature (the Levenberg-Marquardt curve standing in for the
  // trust-region solution). mu is bracketed by values known too small (lo: not positive definite,
  // or a step too long) and too large (hi: a step shorter than the radius allows).
  if (speculation_) speculation_->forget();  // of another system
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  double mu = std::max(fit_radius ? mu_ : 0.25 * mu_, opt_.min_shift);
  bool have = false;
  Eigen::VectorXd best;
  double best_mu = 0.0, best_length = 0.0;
  auto inside = [&](double guess) { return guess > lo && guess < hi && std::isfinite(guess); };
  for (int trial = 0; (trial < kShiftTrials || !have) && mu <= opt_.max_shift; ++trial) {
    Eigen::VectorXd step;
    std::string error;
    // The shift after this one should it not be positive definite (lo = mu then).
    const double next = std::isfinite(hi) ? std::sqrt(mu * hi) : std::max(10.0 * mu, opt_.indefinite_shift);
    const Solve status = solve_shifted(sys, mu, sys.rhs, true, step, error, next <= opt_.max_shift ? next : 0.0);
    if (status == Solve::failed) return {true, Termination::failure, error};
    if (status == Solve::not_positive_definite) {
      ++statistics.not_positive_definite;
      lo = mu;
      mu = next;
      continue;
    }
    if (step.size() != n_ || !step.allFinite())
      return {true, Termination::failure, fmt::format("non-finite Newton step (shift mu {:.3g})", mu)};
    const double l = step_length(step, sys.len);
    if (!fit_radius) {
      have = true;
      best = step;
      best_mu = mu;
      best_length = l;
      break;
    }
    // Keep the longest step within the radius, else the shortest.
    if (!have || (l <= radius_ ? (best_length > radius_ || l > best_length) : l < best_length)) {
      have = true;
      best = step;
      best_mu = mu;
      best_length = l;
    }
    if (l > 1.25 * radius_) {
      lo = mu;
      const double guess = shift_for_length(step, sys, mu, l, radius_);
      mu = inside(guess) ? guess : std::isfinite(hi) ? std::sqrt(lo * hi) : 10.0 * mu;
      continue;
    }
    if (l < 0.5 * radius_ && mu > opt_.min_shift) {
      // A longer step may be allowed: below the guess's reach (the step saturating at the Newton
      // step as mu -> 0) go straight to min_shift, where a convex H gives the Newton step itself.
      hi = mu;
      const double guess = shift_for_length(step, sys, mu, l, radius_);
      mu = inside(guess) ? std::max(guess, opt_.min_shift) : lo > 0.0 ? std::sqrt(lo * hi) : opt_.min_shift;
      continue;
    }
    break;
  }
  if (!have)
    return {true, Termination::stalled,
            fmt::format("stalled: H + mu D not positive definite for any shift up to {:.3g} (relative residual "
                        "{:.3g})",
                        opt_.max_shift, res_.relative)};
  mu_ = best_mu;
  p = std::move(best);
  length = best_length;
  if (length > radius_) {
    p *= radius_ / length;
    length = radius_;
  }
  return {};
}

double Solver::shift_for_length(const Eigen::VectorXd& p, const System& sys, double mu, double length,
                                double target) {
  // Newton's method on 1 / |p(mu)| (Hebden, More-Sorensen), exact when one mode or a free dof
  // dominates the step: dp/dmu = -(H + mu D)^-1 D p. The 2-norm stands in for the max-norm.
  Eigen::VectorXd q;
  std::string error;
  if (solve_shifted(sys, mu, p.cwiseProduct(sys.diag), false, q, error) != Solve::ok) return -1.0;
  const Eigen::VectorXd mp = p.cwiseProduct(sys.len);
  const double norm = mp.norm();
  if (q.size() != n_ || !(norm > 0.0)) return -1.0;
  const double goal = 0.9 * target * norm / length;
  const double slope = mp.dot(q.cwiseProduct(sys.len)) / (norm * norm * norm);
  return slope > 0.0 ? mu + (1.0 / goal - 1.0 / norm) / slope : -1.0;
}

Solver::Solve Solver::solve_shifted(const System& sys, double mu, const Eigen::VectorXd& rhs, bool refactor,
                                   Eigen::VectorXd& x, std::string& error, double if_not_pd) {
  const bool by_cg = refactor ? cg_now_ : last_by_cg_;
  // After a capped solve the automatic choice does not pay for a second one to refine a shift.
  if (!refactor && by_cg && opt_.linear == NewtonLinear::automatic && capped_in_a_row_ > 0) return Solve::skipped;
  last_by_cg_ = by_cg;
  if (!by_cg) {
    if (refactor) {
      ++statistics.factorizations;
      detail::FactorStatus status;
      solved_by_ = &factor_;
      if (speculation_ && speculation_->holds(mu)) {
        status = speculation_->take();
        solved_by_ = &speculation_->factor();
      } else if (speculation_ && if_not_pd > 0.0) {
        status = speculation_->factorize_pair(matrix_, factor_, sys.h, sys.pinned, sys.diag, mu, if_not_pd);
      } else {
        if (speculation_) speculation_->forget();
        matrix_.fill(sys.h, Eigen::VectorXd(), sys.pinned, mu * sys.diag);
        status = factor_.factorize(matrix_.get());
      }
      if (status == detail::FactorStatus::fatal) {
        error = fmt::format("CHOLMOD factorization failed (status {})", solved_by_->status());
        return Solve::failed;
      }
      if (status != detail::FactorStatus::ok) return Solve::not_positive_definite;
    }
    x = solved_by_->solve(rhs);
    return Solve::ok;
  }
  // Inexact far from the minimum, tighter as it converges; never below what the products with H
  // resolve.
  const double tolerance = std::clamp(std::sqrt(res_.relative), 1e-12, opt_.cg_forcing);
  ++statistics.cg_solves;
  const detail::CgOutcome out = detail::shifted_cg(sys.h, mu * sys.diag, sys.pinned, rhs, tolerance, cg_cap_, x,
                                                   enthalpy_.threads());
  statistics.cg_iterations += out.iterations;
  if (out.stop == detail::CgStop::negative_curvature) return Solve::not_positive_definite;
  if (opt_.linear == NewtonLinear::automatic && refactor) {
    // A capped solve cost about a factorization and its iterate is the step. Two in a row: the
    // systems have turned stiff (a dense packing, a converging pass), and factorizations go on.
    capped_in_a_row_ = out.stop == detail::CgStop::iteration_cap ? capped_in_a_row_ + 1 : 0;
    if (capped_in_a_row_ >= NewtonOptions::kCappedSolvesBeforeFactorizing) {
      cg_now_ = false;
      statistics.cg_fallbacks = 1;
    }
  }
  return Solve::ok;
}

bool Solver::analyze_if_new_pattern(const Eigen::SparseMatrix<double>& h) {
  if (!analyses() || !matrix_.update_pattern(h, group_, reserved_)) return true;
  ++statistics.analyses;
  if (!factor_.analyze(matrix_.get())) return false;
  set_cg_cap(h);
  return true;
}

void Solver::set_cg_cap(const Eigen::SparseMatrix<double>& h) {
  if (opt_.linear != NewtonLinear::automatic) return;
  const double product = 2.0 * (2.0 * static_cast<double>(h.nonZeros()) - n_);  // flops of H x, full H
  const double cap = common_.get()->fl / (NewtonOptions::kFactorizationSpeedup * std::max(product, 1.0));
  cg_cap_ = static_cast<int>(std::clamp(cap, double(NewtonOptions::kMinimumCgCap), double(opt_.cg_max_iterations)));
}

bool Solver::escape_saddle(const Eigen::VectorXd& direction) {
  Eigen::VectorXd v = direction;
  if (v.size() != n_ || !v.allFinite()) return false;
  if (ev_.gradient.dot(v) > 0.0) v = -v;
  const double length = step_length(v, dof_lengths(state_, dofs_, model_.a));
  if (!(length > 0.0)) return false;
  v *= opt_.escape_step / length;
  const double energy = ev_.energy.total();
  std::string error;
  double t = 1.0;
  for (int b = 0; b <= opt_.max_backtracks; ++b, t *= 0.5) {
    Evaluation tev;
    if (!try_step(t * v, Need::value, tev, error)) return false;
    if (!tev.feasible) {
      ++statistics.infeasible_trials;
      continue;
    }
    const double noise = opt_.roundoff_energy * (energy_magnitude(ev_.energy) + energy_magnitude(tev.energy));
    if (tev.energy.total() < energy - noise) {
      if (!evaluate(trial_, Need::hessian, tev, error)) return false;
      accept(std::move(tev), nullptr);
      ++statistics.saddle_escapes;
      radius_ = opt_.max_step;
      return true;
    }
  }
  return false;
}

MinimizeSummary Solver::finish(Termination t, std::string message, bool certify) {
  MinimizeSummary s;
  s.termination = t;
  s.iterations = iterations_;
  s.evaluations = evaluations_;
  s.enthalpy = ev_.energy.total();
  s.residual = res_;
  if (certify && n_ > 0) {
    if (!inertia_.ok) {
      const Eigen::SparseMatrix<double> h = detail::upper_from_triplets(ev_.triplets, n_);
      inertia_ = inertia_of(h, nullptr);
    }
    if (inertia_.ok) {
      s.negative_modes = inertia_.negative;
      statistics.near_zero_modes = inertia_.near_zero;  // -1 when not counted
      s.certified = t == Termination::converged && inertia_.negative == 0;
      message += fmt::format("; Hessian: {}", inertia_.message);
      if (t == Termination::converged)
        message += s.certified ? " - a local minimum"
                               : fmt::format(" - a saddle ({} escapes tried)", statistics.saddle_escapes);
    } else {
      message += "; certification failed: " + inertia_.message;
    }
  } else if (certify) {
    s.negative_modes = 0;
    statistics.near_zero_modes = 0;
    s.certified = t == Termination::converged;
  }
  if (certify || iterations_ > 0) statistics.pinned_modes = dofs_.translation.empty() ? 0 : 3;
  // Unknown (-1) when not counted; the certification counts them anyway when nothing is near zero.
  s.zero_modes = certify && n_ > 0 && statistics.near_zero_modes < 0
                     ? -1
                     : statistics.pinned_modes + std::max(statistics.near_zero_modes, 0);
  statistics.final_shift = mu_;
  if (speculation_) statistics.spare_factorizations = speculation_->factorizations();
  s.message = std::move(message);
  s.seconds = cpu_seconds() - t0_;
  return s;
}

double Solver::floor_ratio(const State& s, const Evaluation& ev, double* largest_floor) const {
  Eigen::VectorXd floor = detail::roundoff_floor(s, dofs_, ev, model_, enthalpy_.pressure(), opt_.floor_factor);
  if (has_measured_floor()) floor = floor.cwiseMax(measured_floor_);
  const ResidualScales scales = residual_scales(s, model_, enthalpy_.pressure());
  const Eigen::VectorXd relative = relative_gradient(ev.gradient, dofs_, scales).cwiseAbs();
  if (largest_floor) *largest_floor = n_ > 0 ? floor.maxCoeff() : 0.0;
  return n_ > 0 ? (relative.array() / (opt_.tolerance + floor.array())).maxCoeff() : 0.0;
}

double Solver::roundoff_floor_ratio() {
  res_.floor_ratio = floor_ratio(state_, ev_, &res_.floor);
  return res_.floor_ratio;
}

bool Solver::measure_floor() {
  if (opt_.noise_shifts == 0 || floor_measured_) return false;
  floor_measured_ = true;
  Eigen::VectorXd noise = detail::measured_gradient_noise(state_, dofs_, ev_, enthalpy_, opt_.noise_shifts);
  evaluations_ += opt_.noise_shifts;
  if (noise.size() != n_) return false;
  measured_floor_ = opt_.noise_factor * noise;
  return true;
}

MinimizeSummary Solver::run() {
  std::string why;
  if (!opt_.is_valid(&why)) return finish(Termination::failure, "invalid options: " + why, false);
  if (static_cast<int>(dofs_.translation.size()) != state_.size() ||
      static_cast<int>(dofs_.rotation.size()) != state_.size())
    return finish(Termination::failure, "the DofMap was not built for this state (sphere count differs)", false);
  if (const std::string bad = non_finite_state(state_); !bad.empty())
    return finish(Termination::failure, "non-finite " + bad + " in the starting state", false);
  if (!evaluate(state_, Need::hessian, ev_, why)) return finish(Termination::failure, "at the start: " + why, false);
  if (!ev_.feasible)
    return finish(Termination::failure,
                  fmt::format("the start is infeasible: overlap past the hard limit delta_max = {:.3g} (or a "
                              "periodic box not longer than {:.6g}, twice the reach of the neighbour searches)",
                              model_.delta_max, model_.min_periodic_length()),
                  false);
  mu_ = opt_.initial_shift;
  radius_ = opt_.max_step;
  if (opt_.pattern_margin > 0.0) reserve_near_contacts();
  trial_ = state_;
  if (opt_.barrier_duals) restart_duals();

  while (true) {
    res_ = residual(state_, ev_);
    if (!std::isfinite(res_.relative)) return finish(Termination::failure, "non-finite residual", false);
    bool at_floor = false;
    if (res_.relative > opt_.tolerance && iterations_ < opt_.max_iterations) {
      const Outcome o = newton_step();
      if (!o.done) continue;
      if (o.termination != Termination::stalled)
        return finish(o.termination, o.message, o.termination != Termination::failure);
      double ratio = roundoff_floor_ratio();
      if (ratio > 1.0 && measure_floor()) {
        ratio = roundoff_floor_ratio();
        if (ratio > 1.0 && iterations_ < opt_.max_iterations) {
          // Some residual stands above its measured rounding: go on, now judging steps by it.
          radius_ = opt_.max_step;
          continue;
        }
      }
      at_floor = ratio <= 1.0;
      if (!at_floor)
        return finish(o.termination,
                      fmt::format("{}; the largest residual is {:.3g} times tolerance plus its round-off floor{}",
                                  o.message, ratio, has_measured_floor() ? " (estimated or measured)" : ""),
                      true);
    }
    if (res_.relative <= opt_.tolerance || at_floor) {
      Eigen::VectorXd direction;
      if (n_ > 0) {
        const Eigen::SparseMatrix<double> h = detail::upper_from_triplets(ev_.triplets, n_);
        inertia_ = inertia_of(h, &direction);
      }
      if (inertia_.ok && inertia_.negative > 0 && statistics.saddle_escapes < opt_.max_saddle_escapes &&
          iterations_ < opt_.max_iterations && escape_saddle(direction)) {
        inertia_ = Inertia{};
        continue;
      }
      if (at_floor)
        return finish(Termination::converged,
                      fmt::format("converged to the round-off floor: relative residual {:.3g} > tolerance {:.3g}, "
                                  "but within the {:.3g} that double precision resolves at this load{}, after {} "
                                  "iterations",
                                  res_.relative, opt_.tolerance, res_.floor,
                                  has_measured_floor() ? " (with the rounding measured by rigid shifts)" : "",
                                  iterations_),
                      true);
      return finish(Termination::converged,
                    fmt::format("converged: relative residual {:.3g} <= {:.3g} after {} iterations", res_.relative,
                                opt_.tolerance, iterations_),
                    true);
    }
    return finish(Termination::max_iterations,
                  fmt::format("max_iterations: {} iterations, relative residual {:.3g} > {:.3g}", iterations_,
                              res_.relative, opt_.tolerance),
                  true);
  }
}

}  // namespace

int count_zero_modes(const State& state, const DofMap& dofs, const Enthalpy& enthalpy, const NewtonOptions& options) {
  if (dofs.size == 0) return 0;
  Evaluation ev;
  try {
    ev = enthalpy.evaluate(state, dofs, Need::hessian);
  } catch (const std::exception&) {
    return -1;
  }
  if (!ev.feasible || !non_finite(ev, dofs).empty()) return -1;
  const Eigen::SparseMatrix<double> h = detail::upper_from_triplets(ev.triplets, dofs.size);
  const Inertia inertia = hessian_inertia(h, options.certify_shift, pin_translations(h, dofs), options.certify_floor);
  if (!inertia.ok) return -1;
  return (dofs.translation.empty() ? 0 : 3) + inertia.near_zero;
}

MinimizeSummary minimize_newton(State& state, const DofMap& dofs, const Enthalpy& enthalpy,
                                const NewtonOptions& options, NewtonStatistics* statistics) {
  // The state changes only when a step is accepted: a failure at the start leaves it untouched.
  Solver solver(state, dofs, enthalpy, options);
  MinimizeSummary summary = solver.run();
  if (statistics) *statistics = solver.statistics;
  return summary;
}

}  // namespace oedo
