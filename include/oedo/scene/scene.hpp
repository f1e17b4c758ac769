#pragma once
// A scene: every input parameter of a run, as plain data in the user's reduced units
// (lengths in 2a, energies in E_o, pressures in P_o). The registry in parameters.hpp gives each
// field its TOML key, default, unit, meaning and allowed range; nothing else reads TOML.
#include <cstdint>
#include <string>

namespace oedo {

enum class BondMode { none, permanent, breakable };
enum class BreakRule { all_over_limit, most_stretched };
enum class LoadingModel { slab, piston, bulk };
enum class BoxMode { fixed, iso, z };
enum class PressureProtocol { geometric, linear };
enum class SolverKind { explicit_stepper, lbfgs, newton };
/// The library that drives L-BFGS (solver.lbfgs_library).
enum class LbfgsLibrary { lbfgspp, nlopt, oedo };
/// Which size of the residual forces the stop rule reads (solver.residual_norm): the largest
/// sphere's, or their root mean square (|F|_2 / sqrt(N), the 2-norm other codes stop on).
enum class ResidualNorm { max, rms };
/// How Newton solves its shifted systems (solver.newton_linear): a sparse Cholesky factorization,
/// conjugate gradients to a relative residual that tightens as the minimization converges, or
/// conjugate gradients until they cost about a factorization, then factorizations for the rest of
/// the minimization.
enum class NewtonLinear { cholmod, cg, automatic };
enum class InitialKind { sediment, random, two_spheres, tetrahedron, column, file };

struct Scene {
  std::uint64_t seed = 1;

  struct System {
    int N = 500;                 ///< number of spheres (sediment); lattices fix their own count
    int pins_per_sphere = 200;   ///< n_t
    double theta_min = 0.2;      ///< minimum angle between two pins of a sphere [rad]
  } system;

  struct Box {
    double Lx = 11.0;  ///< periodic lateral size [2a]
    double Ly = 11.0;
    double Lz = 0.0;   ///< bulk only: periodic height [2a]; 0 = from N and initial.phi
  } box;

  struct Bonds {
    BondMode mode = BondMode::breakable;
    double rest_length = 0.5;      ///< l_o [2a]
    double creation_length = 0.5;  ///< l_a [2a]
    double fragility = 9.0;        ///< E_d / E_o
    BreakRule breaking = BreakRule::all_over_limit;
  } bonds;

  struct Core {
    double c_core = 10.0;     ///< k_c = c_core E_d / a^2
    double stiffness = 0.0;   ///< absolute k_c [k]; 0 = use c_core
    bool hard_limit = true;   ///< overlap may not exceed a/10
    double barrier_onset = 0.5;  ///< barrier acts for overlap > barrier_onset * a/10
  } core;

  struct Loading {
    LoadingModel model = LoadingModel::piston;
    BoxMode box = BoxMode::z;  ///< bulk only: which box lengths are degrees of freedom
  } loading;

  struct Pressure {
    PressureProtocol protocol = PressureProtocol::geometric;
    double first = 0.01;               ///< P_1 [P_o]
    double ratio = 1.2589254117941673; ///< 10^0.1
    double step = 0.1;                 ///< linear protocol increment [P_o]
    double max = 1.0e4;                ///< P_max [P_o]
    bool unload = false;               ///< after P_max, the same pressures back down to P_1
  } pressure;

  struct Initial {
    InitialKind kind = InitialKind::sediment;
    int aggregate_size = 16;    ///< N_a
    double contact_gap = 0.0;   ///< g_c [2a]
    double phi = 0.3;           ///< kind = random: volume fraction of the random start
    int column_layers = 8;
    int column_missing = -1;    ///< index of a removed particle, -1 = none
    std::string file;           ///< text file for kind = file
  } initial;

  struct Solver {
    SolverKind kind = SolverKind::newton;
    double tolerance = 1e-10;    ///< relative residual force (implicit solvers)
    ResidualNorm residual_norm = ResidualNorm::max;  ///< lbfgs: what tolerance bounds
    int max_iterations = 20000;  ///< Newton iterations per minimization (a fresh sediment needs thousands)
    int max_evaluations = 200000;  ///< L-BFGS energy evaluations per minimization
    int lbfgs_memory = 10;         ///< L-BFGS correction pairs
    LbfgsLibrary lbfgs_library = LbfgsLibrary::oedo;  ///< lbfgs: the library that drives it
    /// lbfgs: 0 = diagonal scaling only; n > 0 = preconditioned by the Hessian of each run's start,
    /// refactorized every n iterations (LbfgsOptions::precondition_every). Off by default: on dense
    /// packings a factorization costs many evaluations (bench/README.md).
    int lbfgs_precondition_every = 0;
    int max_passes = 500;        ///< minimize + bond pass cycles per pressure
    int threads = 1;             ///< threads for the bond and core terms; results depend on the count
    /// newton: L-BFGS first, down to this relative residual (0 = off), for the minimizations that
    /// start above lbfgs_approach_from (0 = every one), i.e. far from equilibrium, with at most
    /// lbfgs_approach_budget evaluations per degree of freedom; Newton goes on from where it stopped.
    double lbfgs_approach = 1e-2;
    double lbfgs_approach_from = 100.0;
    double lbfgs_approach_budget = 5.0;
    /// newton: the approach's preconditioner (as lbfgs_precondition_every). On by default: a fresh
    /// sediment's network is sparse, its factorization cheap, and the collapse 1.7x cheaper.
    int lbfgs_approach_precondition_every = 100;
    /// newton: the approach's library. NLopt: over the default scene's seeds 1-10 the first
    /// pressure took a median 6.36 s with it and 6.29 s with LBFGSpp, and switching would move every
    /// measured path (bench/README.md, session 22).
    LbfgsLibrary lbfgs_approach_library = LbfgsLibrary::nlopt;
    /// newton: the approach also in the passes after a pressure's first one. They start from an
    /// equilibrium plus the bonds one pass changed, which Newton settles in fewer iterations.
    bool lbfgs_approach_after_bond_pass = false;
    /// newton: in a pressure's first pass, after this many Newton iterations still above
    /// lbfgs_approach, L-BFGS takes over down to lbfgs_approach with at most lbfgs_takeover_budget
    /// evaluations per dof, then Newton again, in turn (0 = Newton alone), except in packings the
    /// barrier makes 1e4 times stiffer than their springs. Off by default: from identical starts
    /// 10 makes first passes 15-17 % cheaper, but whole runs take other paths (two of ten collapsed
    /// at high load) and were not cheaper over ten seeds (881 s against 889 s; bench/README.md,
    /// session 19).
    int newton_patience = 0;
    double lbfgs_takeover_budget = 0.25;
    /// newton: primal-dual curvature for contacts in the hard-limit barrier (NewtonOptions::
    /// barrier_duals); false repeats the paths of builds before it.
    bool barrier_duals = true;
    /// newton: the linear solver of each step. cg costs about N per iteration where a factorization
    /// of the dense slab costs about N^1.4, but at high load the barrier's stiff contacts take it
    /// to hundreds of CG iterations a solve; auto hands over to factorizations there (bench/README.md).
    NewtonLinear newton_linear = NewtonLinear::cholmod;
    double explicit_alpha_max = 0.0;       ///< stability cap on alpha; 0 = from the stiffest spring
    double explicit_move_cap = 0.05;       ///< largest translation per step [2a] (a/10)
    double explicit_stop_displacement = 0.005;  ///< [2a] (a/100)
    int explicit_stop_steps = 20;
    int explicit_max_steps = 1000000;
  } solver;
};

}  // namespace oedo
