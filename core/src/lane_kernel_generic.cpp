// The lane kernels in generic code (lane_kernel_impl.hpp), and the choice
// between them and the AVX2 ones.
#define PETUNE_LANE_NAMESPACE lanes_generic
#define PETUNE_LANE_INSTRUCTION_SET "generic"
#include "lane_kernel_impl.hpp"

namespace petune::internal {

#if PETUNE_LANE_AVX2
namespace lanes_avx2 {
const LaneKernel* Find(const LaneDims& d);
}
#endif

const LaneKernel* FindLaneKernelGeneric(const LaneDims& dims) { return lanes_generic::Find(dims); }

const LaneKernel* FindLaneKernelAvx2(const LaneDims& dims) {
#if PETUNE_LANE_AVX2
  if (__builtin_cpu_supports("avx2")) return lanes_avx2::Find(dims);
#endif
  (void)dims;
  return nullptr;
}

const LaneKernel* FindLaneKernel(const LaneDims& dims) {
  const LaneKernel* avx2 = FindLaneKernelAvx2(dims);
  return avx2 != nullptr ? avx2 : FindLaneKernelGeneric(dims);
}

}  // namespace petune::internal
