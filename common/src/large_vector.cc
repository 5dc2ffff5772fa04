#include "fdm/common/large_vector.h"

#include <sys/mman.h>

namespace fdm::large_vector_detail {

void* MapPages(std::size_t bytes) {
  void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  // Advice only: where transparent huge pages are off this changes nothing.
  ::madvise(p, bytes, MADV_HUGEPAGE);
  return p;
}

void UnmapPages(void* p, std::size_t bytes) { ::munmap(p, bytes); }

}  // namespace fdm::large_vector_detail
