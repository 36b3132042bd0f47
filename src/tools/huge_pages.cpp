// jk_analyze holds whole trials in memory: tens of columns of one double per
// sample, each a few MB, allocated once and written once. On 4 kB pages most
// of that first write is page faults (a third of the tool's time on 3·10^5
// samples). This replaces the global operator new of the executable that
// links it: a block of at least kHuge bytes is taken as whole 2 MB pages and
// advised to the kernel as transparent huge pages (512 times fewer faults);
// smaller ones are malloc's as before. Where THP is off or "never" the advice
// does nothing.
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHuge = 1u << 20, kHugePage = 2u << 20;

void *allocate(std::size_t n) {
  void *p;
  if (n > SIZE_MAX - kHugePage) throw std::bad_alloc();  // no rounding past the top
  if (n >= kHuge) {
    // whole huge pages, as glibc's own glibc.malloc.hugetlb=1 rounds its
    // mmap'd blocks: at most one page (2 MB) more per block
    const std::size_t size = (n + kHugePage - 1) & ~(kHugePage - 1);
    p = std::aligned_alloc(kHugePage, size);
    if (p) madvise(p, size, MADV_HUGEPAGE);
  } else {
    p = std::malloc(n ? n : 1);
  }
  if (!p) throw std::bad_alloc();
  return p;
}

}  // namespace

void *operator new(std::size_t n) { return allocate(n); }
void *operator new[](std::size_t n) { return allocate(n); }
void operator delete(void *p) noexcept { std::free(p); }
void operator delete[](void *p) noexcept { std::free(p); }
void operator delete(void *p, std::size_t) noexcept { std::free(p); }
void operator delete[](void *p, std::size_t) noexcept { std::free(p); }
