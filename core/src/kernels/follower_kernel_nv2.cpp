// Fixed-size follower kernels for nv = 2 (see follower_kernel_impl.hpp).
#include "follower_kernel_impl.hpp"

namespace petune::internal {

kernel_impl::Factory PickFixedKernelNv2(Eigen::Index n, Eigen::Index m, Eigen::Index ne) {
  return kernel_impl::PickFixed<2>(n, m, ne);
}

}  // namespace petune::internal
