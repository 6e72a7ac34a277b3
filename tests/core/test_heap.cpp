// prepare_heap (core/heap.hpp): after it, a block above glibc's default mmap threshold comes from the
// main heap (below the program break) instead of a mapping of its own, freeing it does not shrink the
// heap, the reserved range is advised for huge pages (the kernel's own record, /proc/self/smaps, says
// so where THP is available), and a second call changes nothing. An executable of its own: the
// preparation is process-wide. Under AddressSanitizer (its own allocator) only the report is checked.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "proxima/core/heap.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define PROXIMA_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PROXIMA_TEST_ASAN 1
#endif
#endif

namespace proxima {
namespace {

#if defined(PROXIMA_HAVE_GLIBC_HEAP) && !defined(PROXIMA_TEST_ASAN)
// The VmFlags of the mapping holding address a (empty when none does).
std::string vm_flags_of(const void* a) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool inside = false;
  const auto x = reinterpret_cast<std::uintptr_t>(a);
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= x && x < hi;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      return line;
    }
  }
  return "";
}

bool transparent_huge_pages_available() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(f, mode);
  return !mode.empty() && mode.find("[never]") == std::string::npos;
}
#endif

TEST(Heap, LargeBlocksComeFromTheAdvisedHeapAndStayThere) {
  const HeapPreparation h = prepare_heap(std::size_t(64) << 20);
#if defined(PROXIMA_HAVE_GLIBC_HEAP) && !defined(PROXIMA_TEST_ASAN)
  ASSERT_TRUE(h.heap_settings) << h.note;
  EXPECT_GE(h.reserved, std::size_t(64) << 20);
  // 8 MiB: glibc would map it on its own (default threshold 128 KiB) and unmap it on free
  const std::size_t bytes = std::size_t(8) << 20;
  char* p = static_cast<char*>(std::malloc(bytes));
  ASSERT_NE(p, nullptr);
  const auto brk_after_malloc = reinterpret_cast<std::uintptr_t>(sbrk(0));
  EXPECT_LT(reinterpret_cast<std::uintptr_t>(p) + bytes, brk_after_malloc) << "the block is not in the heap";
  std::memset(p, 0x5a, bytes);
  EXPECT_EQ(p[bytes - 1], 0x5a);
  if (transparent_huge_pages_available()) {
    EXPECT_TRUE(h.huge_pages) << h.note;
    EXPECT_NE(vm_flags_of(p + bytes / 2).find(" hg"), std::string::npos)
        << "the heap's mapping is not advised for huge pages: " << vm_flags_of(p + bytes / 2);
  }
  std::free(p);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(sbrk(0)), brk_after_malloc) << "the heap was trimmed";
  char* q = static_cast<char*>(std::malloc(bytes));  // the freed range again, not a new mapping
  ASSERT_NE(q, nullptr);
  EXPECT_LT(reinterpret_cast<std::uintptr_t>(q) + bytes, reinterpret_cast<std::uintptr_t>(sbrk(0)));
  std::free(q);
#else
  EXPECT_FALSE(h.note.empty()) << "a heap that was not prepared must say why";
#endif
  const HeapPreparation again = prepare_heap();
  EXPECT_FALSE(again.heap_settings);
  EXPECT_FALSE(again.huge_pages);
  EXPECT_EQ(again.reserved, 0u);
  EXPECT_FALSE(again.note.empty());
}

}  // namespace
}  // namespace proxima
