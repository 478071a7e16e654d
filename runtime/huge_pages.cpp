// Huge-page advice for large buffers (see huge_pages.h).
#include "runtime/huge_pages.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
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

void keep_freed_memory() {
#if defined(__GLIBC__)
    // Best effort: a refusal leaves glibc's defaults (which return blocks
    // over 128 KB-32 MB to the system when freed).
    (void)mallopt(M_MMAP_THRESHOLD, 1 << 30);
    (void)mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

void prefault_pages(void* data, std::size_t bytes) {
#if defined(__linux__)
    constexpr std::uintptr_t kPage = 4096;
    constexpr int kPopulateWrite = 23;  // MADV_POPULATE_WRITE, absent from older headers
    if (!data || bytes < (std::size_t(64) << 10)) return;
    const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(data);
    const std::uintptr_t lo = (a + kPage - 1) & ~(kPage - 1), hi = (a + bytes) & ~(kPage - 1);
    if (hi <= lo) return;
    // aligned pieces of whole huge pages, so no huge page is split between
    // two threads
    constexpr std::uintptr_t kPiece = std::uintptr_t(4) << 20;
    const std::uintptr_t base = lo & ~(kPiece - 1);
    const std::size_t pieces = static_cast<std::size_t>((hi - base + kPiece - 1) / kPiece);
    auto populate = [&](std::size_t i) {
        const std::uintptr_t b = std::max(lo, base + i * kPiece), e = std::min(hi, base + (i + 1) * kPiece);
        // EINVAL before Linux 5.14: the pages then fault when written
        if (e > b) (void)madvise(reinterpret_cast<void*>(b), e - b, kPopulateWrite);
    };
    if (pieces == 1) populate(0);
    else tbb::parallel_for(std::size_t(0), pieces, populate);
#else
    (void)data;
    (void)bytes;
#endif
}

}  // namespace strata
