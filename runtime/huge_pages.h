// Large buffers on transparent huge pages (Linux; a no-op elsewhere).
//
// The mesher's working set is a few big arrays touched once each. On the
// virtual machines Strata is benchmarked on, the first touch of a 4 KB page
// costs about 20 us (a paravirtual page fault), so filling 100 MB of fresh
// memory took longer than meshing it; a 2 MB huge page costs about 0.5 ms,
// ten times less per byte. With THP in "madvise" defrag mode the kernel only
// assembles huge pages for ranges that ask for them, hence the advice.
// Advice only changes how memory is backed, never its contents.
#pragma once
#include <cstddef>
#include <vector>

namespace strata {

// Asks for huge pages over the 2 MB pages [data, data + bytes) touches.
// Call before the memory is first written; ranges under 2 MB are ignored.
void advise_huge_pages(const void* data, std::size_t bytes);

// Reserves room for n elements and advises the whole capacity.
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, std::size_t n) {
    if (v.capacity() < n) v.reserve(n);
    advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace strata
