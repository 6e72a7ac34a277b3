// tests/support/no_malloc.hpp: checks that a piece of code allocates nothing on the heap.
//
// Include this header FIRST in a test file (before any Eigen or proxima header). It
//  * turns Eigen's runtime no-malloc check on and makes a tripped eigen_assert throw (not abort);
//  * replaces the global operator new/delete of the test executable with counting versions, so that
//    allocations outside Eigen (std::vector, std::string, ...) are caught too.
// Use:
//   proxima::test::NoMallocScope guard;   // Eigen's check on, counter reset
//   forward_kinematics(model, data, q);
//   EXPECT_EQ(guard.allocations(), 0);
// Only one test file per executable may include it (it defines the global operators).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <stdexcept>

namespace proxima {
namespace test {
struct EigenAssertion : std::logic_error {
  using std::logic_error::logic_error;
};
}  // namespace test
}  // namespace proxima

#ifndef EIGEN_RUNTIME_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#endif
#undef eigen_assert
#define eigen_assert(x) \
  if (!(x)) throw ::proxima::test::EigenAssertion("Eigen assertion failed: " #x)

#include <Eigen/Core>

namespace proxima {
namespace test {

inline std::atomic<long>& allocation_counter() {
  static std::atomic<long> n{0};
  return n;
}

/// While alive: Eigen's no-malloc flag is set and heap allocations are counted.
class NoMallocScope {
 public:
  NoMallocScope() : start_(allocation_counter().load()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(true); }
  NoMallocScope(const NoMallocScope&) = delete;
  NoMallocScope& operator=(const NoMallocScope&) = delete;
  long allocations() const { return allocation_counter().load() - start_; }

 private:
  long start_;
};

}  // namespace test
}  // namespace proxima

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"  // malloc/free pairs by design
#endif

void* operator new(std::size_t n) {
  ++proxima::test::allocation_counter();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  ++proxima::test::allocation_counter();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// the nothrow forms too (std::stable_sort's buffer uses them): each is freed by the delete below, and
// a new from the runtime paired with this delete is a mismatch that AddressSanitizer reports
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  ++proxima::test::allocation_counter();
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  ++proxima::test::allocation_counter();
  return std::malloc(n ? n : 1);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
