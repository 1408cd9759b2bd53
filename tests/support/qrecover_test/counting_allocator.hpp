// Heap-allocation counting for tests. Linking the qrecover_counting_allocator OBJECT library
// (tests/support/counting_allocator.cpp) into a test executable replaces every global operator
// new and delete with a counting one; these functions read the counts. Only what happens
// between start_counting() and stop_counting() is counted, so Catch2's allocations elsewhere
// do not matter.
#pragma once

#include <cstddef>

namespace qrecover_test {

struct AllocationCounts {
  std::size_t allocations = 0;    ///< calls of any operator new (each array counts once)
  std::size_t deallocations = 0;  ///< calls of any operator delete with a non-null pointer
};

/// Resets both counts to zero and starts counting.
void start_counting() noexcept;
/// Stops counting and returns what was counted since start_counting().
AllocationCounts stop_counting() noexcept;
/// The counts so far, without stopping.
AllocationCounts allocation_counts() noexcept;

}  // namespace qrecover_test
