#pragma once
// OpenMP parallel regions that would run on one thread anyway run as plain calls.
//
// CHOLMOD's supernodal factorization opens parallel regions for its inner loops, and oedo keeps
// them on one thread (cholmod_wrap.cpp). libgomp still builds a team of one for each and ends it at
// a barrier whose last arrival wakes the other members, of which there are none, by a futex system
// call: 3442 of them per analysis, factorization, certification and zero-mode count of a main-job
// state (strace), 1.6-1.8 ms of a 6-13 ms factorization on this project's virtual machine
// (bench/README.md, session 28).
// serial_regions.cpp defines GCC's entry point for a parallel region, GOMP_parallel, in the
// program itself, which the dynamic linker binds ahead of libgomp's for CHOLMOD as for oedo: a
// region OpenMP would give one thread (one requested, or no active level left), opened where no
// team of more than one runs, calls its body directly; every other goes on to libgomp. Inside such
// a body omp_get_num_threads() is 1 and omp_get_thread_num() 0, as in the team of one, so the
// results are the same bits. (Two factorizations at once, ShiftSpeculation, run on threads outside
// any OpenMP team for this reason: in a team of two their regions would go to libgomp.)

namespace oedo::detail {

/// On by default; off sends every region to libgomp (to compare, in tests and benchmarks).
void set_serial_regions_inline(bool on);
bool serial_regions_inline();

/// Regions run as plain calls since the program started (a test that the binding took).
long serial_regions_run_inline();

}  // namespace oedo::detail
