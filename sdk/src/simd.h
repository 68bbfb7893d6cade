// Which SIMD kernels this build of the SDK has, and which of them this CPU runs.
//
// FACET_SDK_NO_SIMD (CMake FACET_SDK_SIMD=OFF) builds only the portable paths, as CPUs without
// SSE2 run them. The AVX2 and AVX-512 kernels are compiled with target attributes and chosen at
// run time (g_cpu_avx2, g_cpu_avx512), so the library itself still runs on any x86-64.
// FACET_SDK_NO_AVX2 builds without the AVX2 and AVX-512 kernels, FACET_SDK_NO_AVX512 without the
// AVX-512 ones; every path computes the same bytes.
#pragma once

#if (defined(__SSE2__) || defined(_M_X64)) && !defined(FACET_SDK_NO_SIMD)
#include <emmintrin.h>
#include <xmmintrin.h>
#define FACET_HAVE_SSE2 1
#else
#define FACET_HAVE_SSE2 0
#endif

#if FACET_HAVE_SSE2 && (defined(__GNUC__) || defined(__clang__)) && !defined(FACET_SDK_NO_AVX2)
// GCC 12 warns inside its own AVX-512 intrinsics (their undefined pass-through operands).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#define FACET_HAVE_AVX2 1
#else
#define FACET_HAVE_AVX2 0
#endif

// AVX-512 F, BW, VL and VBMI, as the rigid part and the prototype blend use them.
#if FACET_HAVE_AVX2 && !defined(FACET_SDK_NO_AVX512)
#define FACET_HAVE_AVX512 1
#define FACET_AVX512_TARGET "avx2,avx512f,avx512bw,avx512vl,avx512vbmi"
#else
#define FACET_HAVE_AVX512 0
#endif

namespace facet {

#if FACET_HAVE_AVX2
// Decided once at start-up (no lazy initialization, so no guard or lock in a job's Run()).
extern const bool g_cpu_avx2;
#endif
#if FACET_HAVE_AVX512
extern const bool g_cpu_avx512;
#endif

}  // namespace facet
