// Shared by the solver tests: seeded random problems, the malloc counter.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "itasc/solver/problem.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::solver::test {

// malloc/calloc/realloc calls by this thread while a MallocCounter lives (test_wdls.cpp wraps them).
class MallocCounter {
 public:
  MallocCounter();
  ~MallocCounter();
  std::size_t count() const;

 private:
  std::size_t start_;
};

// Both kinds of allocation during f().
template <class F>
std::size_t allocations_during(F&& f) {
  itasc::testing::AllocationCounter news;
  MallocCounter mallocs;
  f();
  return news.count() + mallocs.count();
}

// One random level: m rows of rank <= rank (rank < m makes it rank-deficient).
inline Eigen::MatrixXd random_rows(std::mt19937& rng, int m, int n, int rank) {
  std::normal_distribution<double> N(0.0, 1.0);
  auto randn = [&](int r, int c) {
    Eigen::MatrixXd M(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) M(i, j) = N(rng);
    return M;
  };
  if (rank >= std::min(m, n)) return randn(m, n);
  return randn(m, rank) * randn(rank, n);
}

inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}
inline int uniform_int(std::mt19937& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}

}  // namespace itasc::solver::test
