// Counts heap allocations made by the current thread, to prove the control loop allocates nothing.
//   itasc::testing::AllocationCounter counter;
//   cycle();
//   EXPECT_EQ(counter.count(), 0u);
#pragma once

#include <cstddef>

namespace itasc::testing {

// Allocations made by this thread since construction: any form of operator new, and malloc,
// calloc and realloc called from the code linked into the test (Eigen's allocations among them).
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  std::size_t count() const;

 private:
  std::size_t start_;
};

}  // namespace itasc::testing
