#pragma once
// Counts the heap allocations of the whole process while a CountAllocations
// object lives. It replaces the global operator new/delete (every form) and
// interposes glibc's malloc family, which OpenCV's cv::fastMalloc and the C
// libraries allocate through; operator new allocates with malloc, so each
// allocation is counted once. It defines these functions, so it is included
// by one test file of a binary, and only in test binaries.
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <new>

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void* __libc_valloc(size_t size);
void* __libc_pvalloc(size_t size);
void __libc_free(void* p);
}

namespace ulysse::testing {

// "Image-sized": a 640x480 gray frame is 300 KiB, its 16-bit derivatives
// 600 KiB; a segment or match vector of a frame is a few KiB.
constexpr size_t kLargeAllocationBytes = 64 << 10;

struct AllocationCounts {
  long all = 0;
  size_t bytes = 0;  // requested, over all of them
  long large = 0;  // more than kLargeAllocationBytes
  size_t largest = 0;
};

namespace detail {
inline std::atomic<bool> counting{false};
inline std::atomic<long> all{0}, large{0};
inline std::atomic<size_t> largest{0}, bytes{0};
inline void Count(size_t size) {
  if (!counting.load(std::memory_order_relaxed)) return;
  all.fetch_add(1, std::memory_order_relaxed);
  bytes.fetch_add(size, std::memory_order_relaxed);
  if (size > kLargeAllocationBytes) large.fetch_add(1, std::memory_order_relaxed);
  size_t seen = largest.load(std::memory_order_relaxed);
  while (size > seen && !largest.compare_exchange_weak(seen, size, std::memory_order_relaxed)) {
  }
}
}  // namespace detail

// Counts from construction to counts(); one at a time.
class CountAllocations {
 public:
  CountAllocations() {
    detail::all = 0;
    detail::large = 0;
    detail::largest = 0;
    detail::bytes = 0;
    detail::counting = true;
  }
  ~CountAllocations() { detail::counting = false; }
  AllocationCounts counts() const {
    detail::counting = false;
    return {detail::all.load(), detail::bytes.load(), detail::large.load(), detail::largest.load()};
  }
};

}  // namespace ulysse::testing

extern "C" {
void* malloc(size_t size) {
  ulysse::testing::detail::Count(size);
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  ulysse::testing::detail::Count(count * size);
  return __libc_calloc(count, size);
}
void* realloc(void* p, size_t size) {
  ulysse::testing::detail::Count(size);
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
void* memalign(size_t alignment, size_t size) {
  ulysse::testing::detail::Count(size);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  ulysse::testing::detail::Count(size);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  ulysse::testing::detail::Count(size);
  void* p = __libc_memalign(alignment, size);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(size_t size) {
  ulysse::testing::detail::Count(size);
  return __libc_valloc(size);
}
void* pvalloc(size_t size) {
  ulysse::testing::detail::Count(size);
  return __libc_pvalloc(size);
}
}

// The global operator new/delete, replaced: through the counted malloc.
namespace ulysse::testing::detail {
inline void* NewOrThrow(size_t size) {
  for (;;) {
    if (void* p = malloc(size ? size : 1)) return p;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}
inline void* AlignedNewOrThrow(size_t size, std::align_val_t alignment) {
  const size_t a = std::max(static_cast<size_t>(alignment), sizeof(void*));
  for (;;) {
    void* p = nullptr;
    if (posix_memalign(&p, a, size ? size : 1) == 0) return p;
    std::new_handler handler = std::get_new_handler();
    if (!handler) throw std::bad_alloc();
    handler();
  }
}
}  // namespace ulysse::testing::detail

void* operator new(size_t size) { return ulysse::testing::detail::NewOrThrow(size); }
void* operator new[](size_t size) { return ulysse::testing::detail::NewOrThrow(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept { return malloc(size ? size : 1); }
void* operator new[](size_t size, const std::nothrow_t&) noexcept { return malloc(size ? size : 1); }
void* operator new(size_t size, std::align_val_t a) { return ulysse::testing::detail::AlignedNewOrThrow(size, a); }
void* operator new[](size_t size, std::align_val_t a) { return ulysse::testing::detail::AlignedNewOrThrow(size, a); }
void* operator new(size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return ulysse::testing::detail::AlignedNewOrThrow(size, a);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return ulysse::testing::detail::AlignedNewOrThrow(size, a);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { free(p); }
void operator delete[](void* p) noexcept { free(p); }
void operator delete(void* p, size_t) noexcept { free(p); }
void operator delete[](void* p, size_t) noexcept { free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { free(p); }
void operator delete(void* p, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { free(p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { free(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { free(p); }
