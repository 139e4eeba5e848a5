// libFuzzer target: the URDF loader (robot and object), then kinematics on what it accepted:
// forward kinematics at the initial configuration and the pose and Jacobian of the first 64
// frames, which must succeed for every model the loader accepted.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "itasc/core/diagnostic.hpp"
#include "itasc/kinematics/model.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace itasc;
  namespace kin = itasc::kinematics;
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  Diagnostics diags;
  kin::UrdfOptions options;
  options.controlled = size % 2 == 0;
  const auto model = kin::load_urdf_string(in, diags, options, "fuzz.urdf");
  std::ostringstream sink;
  render_text(sink, diags, {.show_source = false});
  render_json(sink, diags);
  if (!model) return 0;
  kin::Data d(*model);
  const Eigen::VectorXd q = model->initial_configuration();
  if (!kin::forward_kinematics(*model, d, q).ok()) abort();
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model->nq());
  const int frames = model->num_frames();
  for (int f = 0; f < frames && f < 64; ++f) {
    Eigen::Isometry3d T;
    if (!kin::frame_pose_jacobian(*model, d, q, f, T, J).ok()) abort();
    if (!kin::frame_jacobian(*model, d, f, J).ok()) abort();
    (void)model->frame_support(f);
  }
  return 0;
}
