// The lane kernels in generic code (lane_kernel_impl.hpp), and the choice
// between them and the AVX2 and AVX-512VL ones.
#define PETUNE_LANE_NAMESPACE lanes_generic
#define PETUNE_LANE_INSTRUCTION_SET "generic"
#include "lane_kernel_impl.hpp"

namespace petune::internal {

#if PETUNE_LANE_X86
namespace lanes_avx2 {
const LaneKernel* Find(const LaneDims& d);
}
namespace lanes_avx512 {
const LaneKernel* Find(const LaneDims& d);
}
#endif

const LaneKernel* FindLaneKernelGeneric(const LaneDims& dims) { return lanes_generic::Find(dims); }

const LaneKernel* FindLaneKernelAvx2(const LaneDims& dims) {
#if PETUNE_LANE_X86
  if (__builtin_cpu_supports("avx2")) return lanes_avx2::Find(dims);
#endif
  return FindLaneKernelGeneric(dims);
}

const LaneKernel* FindLaneKernel(const LaneDims& dims) {
#if PETUNE_LANE_X86
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl"))
    return lanes_avx512::Find(dims);
  if (__builtin_cpu_supports("avx2")) return lanes_avx2::Find(dims);
#endif
  return FindLaneKernelGeneric(dims);
}

}  // namespace petune::internal
