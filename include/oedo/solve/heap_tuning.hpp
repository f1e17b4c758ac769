#pragma once
// Keeps freed heap memory in the process instead of handing it back to the kernel at every free.
// A Newton iteration allocates and frees blocks of megabytes (`perf`: the page faults sit under
// CHOLMOD's supernodal factorization and the Hessian's assembly), and with glibc's defaults
// whether such a block comes back from the heap or from fresh, faulting pages depends on the
// allocation history: ten later steps of the main job, resumed, took 47600
// minor faults with one binary and 115700 with another of the same code, 16460 with this tuning
// (2-5 % less CPU; a whole main job: the same). Results are the same bit for bit (bench/README.md).
namespace oedo {

/// glibc's largest mmap threshold on 64-bit (HEAP_MAX_SIZE / 2): blocks below it come from the heap.
inline constexpr int kMmapThreshold = 32 << 20;

/// Raises glibc's mmap threshold to its maximum (kMmapThreshold) and its trim threshold to 1 GiB, once per
/// process; call it first thing in main. False if the C library refused either setting.
bool keep_freed_heap_memory();

}  // namespace oedo
