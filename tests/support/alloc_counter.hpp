#pragma once
// Heap-allocation counting for tests and benchmarks (cf. Drake's LimitMalloc).
//
// Linking `phaselead_alloc_counter` replaces malloc/calloc/realloc/free/aligned_alloc/
// posix_memalign/memalign (and therefore every operator new) with counting wrappers around
// glibc's implementation. Counts are kept per thread, so a guard in one thread ignores what
// another thread (gtest, the LCM comm thread, ...) allocates.
#include <cstdint>

namespace phaselead::testing {

/// Number of allocations (malloc, calloc, realloc, aligned variants) made by the calling
/// thread since it started.
std::int64_t thread_allocation_count() noexcept;
/// Number of allocations made by all threads since the process started.
std::int64_t process_allocation_count() noexcept;

/// Counts the allocations the calling thread makes while the object is alive.
class AllocationCounter {
 public:
  AllocationCounter() noexcept : start_(thread_allocation_count()) {}
  [[nodiscard]] std::int64_t count() const noexcept { return thread_allocation_count() - start_; }

 private:
  std::int64_t start_;
};

}  // namespace phaselead::testing

/// Asserts that `statement` makes no heap allocation on this thread.
#define PHASELEAD_EXPECT_NO_ALLOC(statement)                                  \
  do {                                                                        \
    ::phaselead::testing::AllocationCounter phaselead_alloc_counter_;         \
    statement;                                                                \
    EXPECT_EQ(phaselead_alloc_counter_.count(), 0) << "allocated in: " #statement; \
  } while (0)
