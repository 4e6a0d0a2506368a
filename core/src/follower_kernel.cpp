// Dispatch to the fastest follower kernel (see follower_kernel.hpp).
#include "follower_kernel_impl.hpp"

namespace petune::internal {

// One translation unit per nv (follower_kernel_nv*.cpp).
kernel_impl::Factory PickFixedKernelNv1(Eigen::Index n, Eigen::Index m, Eigen::Index ne);
kernel_impl::Factory PickFixedKernelNv2(Eigen::Index n, Eigen::Index m, Eigen::Index ne);
kernel_impl::Factory PickFixedKernelNv3(Eigen::Index n, Eigen::Index m, Eigen::Index ne);

std::unique_ptr<FollowerKernel> MakeDynamicFollowerKernel(const KernelInputs& in) {
  using Eigen::Dynamic;
  return kernel_impl::Make<Dynamic, Dynamic, Dynamic, Dynamic, Dynamic>(in);
}

std::unique_ptr<FollowerKernel> MakeFollowerKernel(const KernelInputs& in) {
  const FollowerModel& f = *in.model;
  kernel_impl::Factory make = nullptr;
  if (f.ne() == f.ny()) {
    switch (in.nv) {
      case 1: make = PickFixedKernelNv1(f.n(), f.m(), f.ne()); break;
      case 2: make = PickFixedKernelNv2(f.n(), f.m(), f.ne()); break;
      case 3: make = PickFixedKernelNv3(f.n(), f.m(), f.ne()); break;
      default: break;
    }
  }
  return make != nullptr ? make(in) : MakeDynamicFollowerKernel(in);
}

}  // namespace petune::internal
