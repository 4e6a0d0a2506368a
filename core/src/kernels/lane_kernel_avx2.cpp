// The lane kernels compiled for AVX2 (core/CMakeLists.txt gives this file
// -mavx2, and no -mfma: see lane_kernel_impl.hpp). Chosen at run time by
// FindLaneKernel when the CPU has AVX2 but not AVX-512VL.
#define PETUNE_LANE_NAMESPACE lanes_avx2
#define PETUNE_LANE_INSTRUCTION_SET "avx2"
#include "lane_kernel_impl.hpp"
