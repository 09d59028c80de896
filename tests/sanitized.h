// SPDX-License-Identifier: Apache-2.0
// P4PCAL_SANITIZED: defined when this translation unit is built under AddressSanitizer or
// ThreadSanitizer, by GCC (__SANITIZE_ADDRESS__, __SANITIZE_THREAD__) or clang (__has_feature,
// which defines neither of GCC's macros: the tests that skip or shrink under the sanitizers ran
// whole under clang's until this header).
#pragma once

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define P4PCAL_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define P4PCAL_SANITIZED 1
#endif
#endif
