// keep_freed_memory: a large block, once freed, stays in the process for
// reuse (glibc's free bytes count it) where by default it goes back to the
// system at once; advise_huge_pages / prefault_pages leave the memory's
// contents as they were. Each allocator test runs in a child process
// (gtest's exit tests), since malloc's settings are the whole process's.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <numeric>
#include <vector>

#include "runtime/huge_pages.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace strata {
namespace {

#if defined(__GLIBC__)
constexpr std::size_t kBlock = std::size_t(64) << 20;

// Allocates, touches and frees a 64 MB block; exit code 0 if the heap's
// free bytes then hold it.
[[noreturn]] void exit_with_whether_the_freed_block_stays() {
    {
        std::unique_ptr<char[]> p(new char[kBlock]);
        for (std::size_t i = 0; i < kBlock; i += 4096) p[i] = static_cast<char>(i);
        volatile char sink = p[kBlock / 2];
        (void)sink;
    }
    std::exit(mallinfo2().fordblks >= kBlock ? 0 : 1);
}

TEST(HugePages, AFreedBlockStaysForReuseAfterKeepFreedMemory) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");  // a fresh process: no other thread's malloc locks
    EXPECT_EXIT(
        {
            keep_freed_memory();
            exit_with_whether_the_freed_block_stays();
        },
        testing::ExitedWithCode(0), "");
}

TEST(HugePages, AFreedBlockGoesBackToTheSystemByDefault) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    EXPECT_EXIT(exit_with_whether_the_freed_block_stays(), testing::ExitedWithCode(1), "");
}
#endif

TEST(HugePages, AdviceAndPrefaultingKeepTheContents) {
    std::vector<int> v(3 << 20);  // 12 MB: several huge pages
    std::iota(v.begin(), v.end(), 7);
    advise_huge_pages(v.data(), v.size() * sizeof(int));
    prefault_pages(v.data(), v.size() * sizeof(int));
    for (std::size_t i = 0; i < v.size(); i += 1021) ASSERT_EQ(v[i], static_cast<int>(i) + 7) << i;
    ASSERT_EQ(v.back(), static_cast<int>(v.size()) + 6);
}

}  // namespace
}  // namespace strata
