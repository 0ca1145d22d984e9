// Allocator for the large float buffers (parameters, gradients, optimiser moments,
// activation arenas).
//
// A training step walks several megabytes of these buffers with large strides (weight
// rows 2 KB apart, GEMM panels spanning hundreds of rows), so with 4 KiB pages it spends a
// measurable share of its time in TLB misses. Buffers of 2 MiB and more are therefore
// aligned to 2 MiB and marked MADV_HUGEPAGE, which lets the kernel back them with
// transparent huge pages where it is configured to ("madvise" or "always"). It is a hint:
// without huge pages the buffers behave exactly as before. Smaller buffers are 64-byte
// aligned, as Eigen's aligned_allocator would make them.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace dspbench::nn {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;
  static constexpr std::size_t kCacheLine = 64;

  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    const std::size_t align = bytes >= kHugePage ? kHugePage : kCacheLine;
    // aligned_alloc wants a size that is a multiple of the alignment.
    const std::size_t rounded = (bytes + align - 1) / align * align;
    void* p = std::aligned_alloc(align, rounded == 0 ? align : rounded);
    if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (align == kHugePage) ::madvise(p, rounded, MADV_HUGEPAGE);
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t) noexcept { std::free(p); }

  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
};

}  // namespace dspbench::nn
