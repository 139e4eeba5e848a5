// Counts heap allocations made by the current thread, to prove the control loop allocates nothing.
//   itasc::testing::AllocationCounter counter;
//   cycle();
//   EXPECT_EQ(counter.count(), 0u);
#pragma once

#include <cstddef>

namespace itasc::testing {

// Allocations through any form of operator new made by this thread since construction. Lua's
// allocator is the project's own and is checked separately; plain malloc is not counted.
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
