// The lane kernels compiled for AVX-512VL: the same 4-lane (256-bit) code as
// AVX2's with 32 vector registers instead of 16, so that fewer states and
// constants spill (core/CMakeLists.txt gives this file -mavx2 -mavx512f
// -mavx512vl, and no -mfma: see lane_kernel_impl.hpp). Chosen at run time by
// FindLaneKernel when the CPU has AVX-512F and AVX-512VL.
#define PETUNE_LANE_NAMESPACE lanes_avx512
#define PETUNE_LANE_INSTRUCTION_SET "avx512"
#include "lane_kernel_impl.hpp"
