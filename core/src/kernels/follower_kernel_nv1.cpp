// Fixed-size follower kernels for nv = 1 (see follower_kernel_impl.hpp).
#include "follower_kernel_impl.hpp"

namespace petune::internal {

kernel_impl::Factory PickFixedKernelNv1(Eigen::Index n, Eigen::Index m, Eigen::Index ne) {
  return kernel_impl::PickFixed<1>(n, m, ne);
}

}  // namespace petune::internal
