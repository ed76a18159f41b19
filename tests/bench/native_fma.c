/* Native FP32 ceiling of an x86 CPU with AVX-512: 12 independent chains of dependent FMAs per thread,
 * one thread per core (OpenMP). It is the yardstick for volperf's fp32_mad on a PoCL CPU device;
 * build: gcc -O2 -mavx512f -mfma -fopenmp native_fma.c -o native_fma */
#include <immintrin.h>
#include <omp.h>
#include <stdio.h>

#define CHAINS 12

int main(void) {
  const long iterations = 20000000;
  float sink = 0;
  const double t0 = omp_get_wtime();
#pragma omp parallel reduction(+ : sink)
  {
    /* m = 1 and a = tiny keep values finite; the compiler cannot fold FMAs on values it does not know. */
    volatile float one = 1.0f, tiny = 1e-7f;
    const __m512 m = _mm512_set1_ps(one), a = _mm512_set1_ps(tiny);
    __m512 x[CHAINS];
    for (int k = 0; k < CHAINS; ++k) x[k] = _mm512_set1_ps((float)(omp_get_thread_num() + k));
    for (long i = 0; i < iterations; ++i)
#pragma GCC unroll 12
      for (int k = 0; k < CHAINS; ++k) x[k] = _mm512_fmadd_ps(x[k], m, a);
    __m512 s = x[0];
    for (int k = 1; k < CHAINS; ++k) s = _mm512_add_ps(s, x[k]);
    sink += _mm512_reduce_add_ps(s);
  }
  const double seconds = omp_get_wtime() - t0;
  const double flops = 2.0 * 16 * CHAINS * (double)iterations * omp_get_max_threads();
  printf("%.1f GFLOPS (%d threads, checksum %g)\n", flops / seconds * 1e-9, omp_get_max_threads(), sink);
  return 0;
}
