#include "alloc_counter.hpp"

#include <atomic>
#include <cerrno>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);
}

namespace {
// initial-exec TLS: no allocation, no lazy TLS set-up inside malloc itself.
thread_local std::int64_t t_count __attribute__((tls_model("initial-exec"))) = 0;
std::atomic<std::int64_t> g_count{0};
inline void note() noexcept {
  ++t_count;
  g_count.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

namespace phaselead::testing {
std::int64_t thread_allocation_count() noexcept { return t_count; }
std::int64_t process_allocation_count() noexcept { return g_count.load(std::memory_order_relaxed); }
}  // namespace phaselead::testing

extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t al, std::size_t n) {
  note();
  return __libc_memalign(al, n);
}
void* aligned_alloc(std::size_t al, std::size_t n) {
  note();
  return __libc_memalign(al, n);
}
int posix_memalign(void** out, std::size_t al, std::size_t n) {
  note();
  void* p = __libc_memalign(al, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
