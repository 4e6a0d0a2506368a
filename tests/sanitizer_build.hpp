// PETUNE_TEST_UNDER_SANITIZER is defined in a build with ASan, TSan or MSan.
// Tests that measure memory (resident sizes, address-space limits) skip
// there: sanitizers reserve huge address ranges (shadow memory) and keep
// freed memory. GCC says so with __SANITIZE_*__, clang 14 only through
// __has_feature.
#pragma once

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PETUNE_TEST_UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define PETUNE_TEST_UNDER_SANITIZER 1
#endif
#endif
