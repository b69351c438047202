// The equilibrium kernel on four lanes (four MTUs), compiled with -mavx2 -mfma
// (CMakeLists.txt) and called only on CPUs that have both. Nothing here touches
// Eigen or the public types, so no inline function compiled for AVX2 can leak
// into the rest of the library.
#include "equilibrium_kernel.hpp"

#ifdef SPRINTSIM_AVX2_KERNELS
#include <immintrin.h>

// glibc's vector math (libmvec, linked through libm): four doubles per call.
extern "C" __m256d _ZGVdN4v_exp(__m256d);
extern "C" __m256d _ZGVdN4v_log(__m256d);

namespace sprintsim::muscle::kernel {

namespace {
struct VectorMath {
  static __m256d exp(__m256d x) { return _ZGVdN4v_exp(x); }
  static __m256d log(__m256d x) { return _ZGVdN4v_log(x); }
  static __m256d sqrt(__m256d x) { return _mm256_sqrt_pd(x); }
};
}  // namespace

void equilibria4_avx2(const double* packed, const double* a, const double* F, const double* dF, const double* lMT,
                      const double* vMT, bool hessian, double* out) {
  __m256d p[kParameters];
  for (int i = 0; i < kParameters; ++i) p[i] = _mm256_loadu_pd(packed + 4 * i);
  __m256d o[kOut];
  equilibrium_kernel<__m256d, VectorMath>(p[0], p[1], p[2], p[3], p[4], p[5], p[6], _mm256_loadu_pd(a), _mm256_loadu_pd(F),
                                          _mm256_loadu_pd(dF), _mm256_loadu_pd(lMT), _mm256_loadu_pd(vMT), hessian, o);
  alignas(32) double lanes[kOut][4];
  for (int k = 0; k < kOut; ++k)
    if (hessian || k < kHess || k >= kLM) _mm256_store_pd(lanes[k], o[k]);
  for (int j = 0; j < 4; ++j)
    for (int k = 0; k < kOut; ++k)
      if (hessian || k < kHess || k >= kLM) out[j * kOut + k] = lanes[k][j];
}

}  // namespace sprintsim::muscle::kernel
#endif
