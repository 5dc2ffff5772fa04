// LargeVector<T>: a std::vector whose big buffers (1 MiB and up) are mapped straight from the
// kernel and marked for transparent huge pages. A million-facet mesh touches a few hundred
// megabytes once; with 4 KiB pages, faulting them in costs more than the geometry itself
// (measured in bench/mesh_bench.cc). Small buffers use the ordinary heap.
//
// Behaves exactly like std::vector (value-initialises, copies, moves); only the allocator differs.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace fdm {

namespace large_vector_detail {
void* MapPages(std::size_t bytes);  // throws std::bad_alloc when the kernel refuses
void UnmapPages(void* p, std::size_t bytes);
inline constexpr std::size_t kThresholdBytes = std::size_t{1} << 20;
}  // namespace large_vector_detail

template <typename T>
struct LargeAllocator {
  using value_type = T;

  LargeAllocator() = default;
  template <typename U>
  LargeAllocator(const LargeAllocator<U>&) noexcept {}  // NOLINT(google-explicit-constructor)

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= large_vector_detail::kThresholdBytes) {
      return static_cast<T*>(large_vector_detail::MapPages(bytes));
    }
    return static_cast<T*>(::operator new (bytes, std::align_val_t{alignof(T)}));
  }

  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes >= large_vector_detail::kThresholdBytes) {
      large_vector_detail::UnmapPages(p, bytes);
    } else {
      ::operator delete (p, std::align_val_t{alignof(T)});
    }
  }

  template <typename U>
  friend bool operator==(const LargeAllocator&, const LargeAllocator<U>&) {
    return true;
  }
};

template <typename T>
using LargeVector = std::vector<T, LargeAllocator<T>>;

}  // namespace fdm
