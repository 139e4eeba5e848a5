// itasc::CC_partial_pff: a feature-space constraint controller that constrains a chosen subset of
// the task's feature coordinates and leaves the others free. A free coordinate's row has weight 0,
// so the engine leaves it out of the solve: the robot may move along it as the other tasks like
// (a laser's spot constrained on a plane, its distance and angles free).
#pragma once

#include <cstdint>
#include <vector>

#include "itasc/runtime/components.hpp"

namespace itasc::runtime {

class PartialFeedForward final : public ConstraintController {
 public:
  // `constrained`: one flag per output (nonzero: constrained). k_p, k_ff, w: one value per output;
  // the entries of free outputs are not used. Per constrained output i:
  //   ydot_d_i = k_ff_i ydot_ff_i + k_p_i (y_d_i - y_i),  error_i = y_d_i - y_i,  weight w_i;
  // per free output: ydot_d_i = 0, error_i = 0, weight 0.
  PartialFeedForward(std::vector<std::uint8_t> constrained, std::vector<double> k_p,
                     std::vector<double> k_ff, std::vector<double> w);

  std::size_t outputs() const noexcept override { return constrained_.size(); }
  Status compute(const CcInput& in, const CcOutput& out) noexcept override;

  bool constrained(std::size_t i) const noexcept { return constrained_[i] != 0; }

 private:
  std::vector<std::uint8_t> constrained_;
  std::vector<double> k_p_, k_ff_, w_;
};

}  // namespace itasc::runtime
