// Fixed-size follower kernels for nv = 3 (see follower_kernel_impl.hpp).
#include "follower_kernel_impl.hpp"

namespace petune::internal {

kernel_impl::Factory PickFixedKernelNv3(Eigen::Index n, Eigen::Index m, Eigen::Index ne) {
  return kernel_impl::PickFixed<3>(n, m, ne);
}

}  // namespace petune::internal
