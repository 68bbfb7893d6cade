// CPU feature detection for the SIMD kernels (simd.h).
#include "simd.h"

namespace facet {

#if FACET_HAVE_AVX2
namespace {
bool detect_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}
}  // namespace
const bool g_cpu_avx2 = detect_avx2();
#endif

#if FACET_HAVE_AVX512
namespace {
bool detect_avx512() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512vbmi");
}
}  // namespace
const bool g_cpu_avx512 = detect_avx512();
#endif

}  // namespace facet
