// Shared by the solver tests: seeded random problems, the allocation count.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "itasc/solver/problem.hpp"
#include "itasc/solver/solver.hpp"

namespace itasc::solver::test {

// Allocations of any kind (operator new, malloc, calloc, realloc) during f().
template <class F>
std::size_t allocations_during(F&& f) {
  itasc::testing::AllocationCounter counter;
  f();
  return counter.count();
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

// A random s x s orthogonal matrix (Q of a uniform random matrix).
inline Eigen::MatrixXd random_orthogonal(std::mt19937& rng, int s) {
  Eigen::MatrixXd G(s, s);
  for (int j = 0; j < s; ++j)
    for (int i = 0; i < s; ++i) G(i, j) = uniform(rng, -1.0, 1.0);
  return Eigen::MatrixXd(Eigen::HouseholderQR<Eigen::MatrixXd>(G).householderQ());
}

}  // namespace itasc::solver::test
