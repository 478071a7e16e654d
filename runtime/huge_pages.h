// Large buffers on transparent huge pages, prefaulted (Linux; a no-op
// elsewhere).
//
// The mesher's working set is a few big arrays touched once each. On the
// virtual machines Strata is benchmarked on, the first touch of a 4 KB page
// costs 10-20 us (a paravirtual page fault), so filling 100 MB of fresh
// memory took longer than meshing it. Huge pages cost several times less per
// byte; with THP in "madvise" defrag mode the kernel only assembles them for
// ranges that ask. What still faults is populated up front, in parallel and
// without a trap per page (MADV_POPULATE_WRITE, Linux 5.14). Neither changes
// the memory's contents.
#pragma once
#include <cstddef>
#include <vector>

namespace strata {

// Asks for huge pages over the 2 MB pages [data, data + bytes) touches.
// Call before the memory is first written; ranges under 2 MB are ignored.
void advise_huge_pages(const void* data, std::size_t bytes);

// Makes the whole pages inside [data, data + bytes) resident (zero if fresh,
// else unchanged), split over the worker threads if large. Best effort.
void prefault_pages(void* data, std::size_t bytes);

// Keeps the memory the process frees for its own later allocations instead
// of handing each large block back to the system at once (glibc: the mmap
// and trim thresholds raised to 1 GB; elsewhere a no-op). For the command
// line tool and the benchmarks, whose stages each allocate and free large
// arrays: a block reused is not faulted in again (see above; measured, a
// `strata run` of the demo takes 9 % less time, one run of the spheres'
// pipeline at 30 cells in a fresh process 6 % less). The process then holds
// about the peak it used, plus what fragmentation adds (14 % more peak
// memory on the demo).
void keep_freed_memory();

// Room for n elements, advised (growth room: not prefaulted).
template <class T, class A>
void reserve_room(std::vector<T, A>& v, std::size_t n) {
    if (v.capacity() < n) v.reserve(n);
    advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

// Room for n elements about to be written: advised and prefaulted.
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, std::size_t n) {
    const bool fresh = v.capacity() < n;
    reserve_room(v, n);
    if (fresh) prefault_pages(v.data(), n * sizeof(T));
}

}  // namespace strata
