// Huge-page advice for large buffers (see huge_pages.h).
#include "runtime/huge_pages.h"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace strata {

void advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
    if (!data || bytes < kHuge) return;
    const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(data), e = a + bytes;
    // Outward to whole huge pages: the kernel places mappings of 2 MB and
    // more on 2 MB boundaries, so a buffer from its own mapping then gets
    // huge pages up to its end; advice spilling onto neighbouring memory
    // only changes how that is backed.
    const std::uintptr_t lo = a & ~(kHuge - 1), hi = (e + kHuge - 1) & ~(kHuge - 1);
    // Advice is best effort: a failure (e.g. THP disabled) changes nothing.
    if (hi > lo) (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
    (void)data;
    (void)bytes;
#endif
}

}  // namespace strata
