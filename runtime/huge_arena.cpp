// Bump allocation over huge-page blocks (see huge_arena.h).
#include "runtime/huge_arena.h"

#include <algorithm>
#include <cstdint>
#include <new>

#include "runtime/huge_pages.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace strata {
namespace {
constexpr std::size_t kHuge = std::size_t(2) << 20;
std::size_t round_up(std::size_t x, std::size_t a) { return (x + a - 1) / a * a; }
}  // namespace

HugeArena::HugeArena(std::size_t block_bytes) : block_bytes_(round_up(std::max(block_bytes, kHuge), kHuge)) {}

HugeArena::~HugeArena() {
    for (const Block& b : blocks_) {
#if defined(__linux__)
        munmap(b.data, b.size);
#else
        ::operator delete(b.data, std::align_val_t(kHuge));
#endif
    }
}

HugeArena::Block HugeArena::new_block(std::size_t bytes) {
    const std::size_t size = round_up(std::max(bytes, block_bytes_), kHuge);
#if defined(__linux__)
    // 2 MB alignment: map one huge page more and trim both ends
    const std::size_t span = size + kHuge;
    void* p = mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) throw std::bad_alloc();
    const std::uintptr_t a = reinterpret_cast<std::uintptr_t>(p), lo = round_up(a, kHuge);
    if (lo > a) munmap(p, lo - a);
    const std::uintptr_t end = a + span, hi = lo + size;
    if (end > hi) munmap(reinterpret_cast<void*>(hi), end - hi);
    char* data = reinterpret_cast<char*>(lo);
#else
    char* data = static_cast<char*>(::operator new(size, std::align_val_t(kHuge)));
#endif
    advise_huge_pages(data, size);
    prefault_pages(data, size);  // sized to what the mesher will use
    return Block{data, size};
}

void* HugeArena::do_allocate(std::size_t bytes, std::size_t alignment) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (bytes == 0) bytes = 1;
    if (!blocks_.empty()) {
        const std::size_t at = round_up(used_, alignment);
        if (at + bytes <= blocks_.back().size) {
            used_ = at + bytes;
            return blocks_.back().data + at;
        }
    }
    blocks_.push_back(new_block(bytes));
    used_ = bytes;
    return blocks_.back().data;
}

}  // namespace strata
