// A bump allocator over large blocks advised for huge pages
// (runtime/huge_pages.h), as a std::pmr::memory_resource. The lattice
// mesher's tet chunks (a few hundred KB each, far below a 2 MB huge page)
// take their storage from one arena, so their first touch costs huge-page
// faults instead of 4 KB ones. Deallocation is a no-op; everything is
// released with the arena. Thread-safe.
#pragma once
#include <cstddef>
#include <memory_resource>
#include <mutex>
#include <vector>

namespace strata {

class HugeArena : public std::pmr::memory_resource {
public:
    // block_bytes: size of each block (rounded up to 2 MB); more blocks are
    // added as needed, a request larger than a block gets its own.
    explicit HugeArena(std::size_t block_bytes = std::size_t(64) << 20);
    ~HugeArena() override;
    HugeArena(const HugeArena&) = delete;
    HugeArena& operator=(const HugeArena&) = delete;

private:
    struct Block {
        char* data;
        std::size_t size;
    };
    void* do_allocate(std::size_t bytes, std::size_t alignment) override;
    void do_deallocate(void*, std::size_t, std::size_t) override {}
    bool do_is_equal(const std::pmr::memory_resource& o) const noexcept override { return this == &o; }
    Block new_block(std::size_t bytes);

    std::mutex mutex_;
    std::size_t block_bytes_;
    std::vector<Block> blocks_;
    std::size_t used_ = 0;  // in blocks_.back()
};

}  // namespace strata
