// proxima/core/heap.hpp: an opt-in, process-wide preparation of glibc's heap for a plan (the stairs
// examples call it first thing; a library never does it behind its user's back).
//
// Why: a plan's set-up and first iteration touch their memory for the first time (~50 MB for a
// 500-stage OCP), and each first touch of a 4 KiB page is a page fault. On a virtual machine with
// paravirtualised paging a fault costs several microseconds (~6 us measured on the 2-core KVM host of
// docs/benchmarks.md#ocp-heap): 13 000 faults, ~80 ms of a 0.28 s plan. glibc also serves every
// block above its mmap threshold (128 KiB at first) by a fresh mapping and unmaps it on free, so that
// the next block of that size faults again.
//
// What prepare_heap() does (Linux with glibc only; elsewhere it does nothing and says so):
//   - blocks up to 32 MiB (glibc's largest threshold) come from the main heap, which is never trimmed:
//     memory freed by the set-up is reused by the solve instead of being unmapped and faulted again;
//   - the heap grows at once by `reserve` bytes (address space only: nothing is touched), and that
//     range is advised for transparent huge pages (madvise(MADV_HUGEPAGE)): where the kernel's THP mode
//     is "madvise" or "always", a first touch then maps 2 MiB, one fault instead of 512.
// Effects are process-wide and last for the process. The iterates do not change (only where blocks
// live). Resident memory grows by whole 2 MiB pages as they are touched.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#define PROXIMA_HAVE_GLIBC_HEAP 1
#endif

namespace proxima {

/// What prepare_heap() could do.
struct HeapPreparation {
  bool heap_settings = false;  ///< mallopt accepted the threshold, trim and top-pad settings
  bool huge_pages = false;     ///< madvise(MADV_HUGEPAGE) accepted the reserved range
  std::size_t reserved = 0;    ///< bytes of address space the heap grew by
  std::string note;            ///< why something was not done (empty when both were)
};

/// Prepares the process's heap as the header comment says; `reserve` bytes of address space for the
/// heap to grow into (96 MiB: the largest of the paper's three plans peaks at ~80 MB; at most 1 GiB).
/// Call it before the first large allocation; calling it again does nothing more.
inline HeapPreparation prepare_heap(std::size_t reserve = std::size_t(96) << 20) {
  HeapPreparation h;
#ifdef PROXIMA_HAVE_GLIBC_HEAP
  static bool done = false;
  if (done) {
    h.note = "already prepared";
    return h;
  }
  done = true;
  const int mmap_threshold = 32 << 20;  // glibc's maximum on 64-bit systems
  h.heap_settings = mallopt(M_MMAP_THRESHOLD, mmap_threshold) == 1 &&
                    mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1 &&
                    mallopt(M_TOP_PAD, int(std::min<std::size_t>(reserve, std::size_t(1) << 30))) == 1;
  if (!h.heap_settings) {
    h.note = "mallopt refused the settings";
    return h;
  }
  // one block beyond the heap's current top: glibc extends the heap by it plus the top pad
  void* probe = std::malloc(std::size_t(1) << 20);
  if (!probe) {
    h.note = "the heap could not grow";
    return h;
  }
  const std::uintptr_t page = std::uintptr_t(sysconf(_SC_PAGESIZE));
  const std::uintptr_t first = (reinterpret_cast<std::uintptr_t>(probe) + page - 1) & ~(page - 1);
  const std::uintptr_t last = reinterpret_cast<std::uintptr_t>(sbrk(0)) & ~(page - 1);
  std::free(probe);
  if (last <= first) {
    h.note = "the block did not come from the main heap";
    return h;
  }
  h.reserved = std::size_t(last - first);
  h.huge_pages = madvise(reinterpret_cast<void*>(first), h.reserved, MADV_HUGEPAGE) == 0;
  if (!h.huge_pages) h.note = "madvise(MADV_HUGEPAGE) refused (a kernel without transparent huge pages)";
#else
  (void)reserve;
  h.note = "not Linux with glibc: the heap is left as it is";
#endif
  return h;
}

}  // namespace proxima
