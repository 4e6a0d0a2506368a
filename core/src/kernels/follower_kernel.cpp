// Dispatch to the fastest follower kernel (see follower_kernel.hpp).
#include "follower_kernel_impl.hpp"

// CMake's PETUNE_FIXED_KERNELS: 0 builds only the Eigen::Dynamic kernel.
#ifndef PETUNE_FIXED_KERNELS
#define PETUNE_FIXED_KERNELS 1
#endif

namespace petune::internal {

#if PETUNE_FIXED_KERNELS
// One translation unit per nv (follower_kernel_nv*.cpp).
kernel_impl::Factory PickFixedKernelNv1(Eigen::Index n, Eigen::Index m, Eigen::Index ne);
kernel_impl::Factory PickFixedKernelNv2(Eigen::Index n, Eigen::Index m, Eigen::Index ne);
kernel_impl::Factory PickFixedKernelNv3(Eigen::Index n, Eigen::Index m, Eigen::Index ne);
#endif

std::unique_ptr<FollowerKernel> MakeDynamicFollowerKernel(const KernelInputs& in) {
  using Eigen::Dynamic;
  return kernel_impl::Make<Dynamic, Dynamic, Dynamic, Dynamic, Dynamic>(in);
}

std::unique_ptr<FollowerKernel> MakeFollowerKernel(const KernelInputs& in) {
  kernel_impl::Factory make = nullptr;
#if PETUNE_FIXED_KERNELS
  const FollowerModel& f = *in.model;
  if (f.ne() == f.ny()) {
    switch (in.nv) {
      case 1: make = PickFixedKernelNv1(f.n(), f.m(), f.ne()); break;
      case 2: make = PickFixedKernelNv2(f.n(), f.m(), f.ne()); break;
      case 3: make = PickFixedKernelNv3(f.n(), f.m(), f.ne()); break;
      default: break;
    }
  }
#endif
  return make != nullptr ? make(in) : MakeDynamicFollowerKernel(in);
}

}  // namespace petune::internal
