/* Native memory-bandwidth yardstick for a CPU: read (sum), copy and triad over 256 MiB arrays with one
 * OpenMP thread per core, best and median of 20 repetitions each, GB/s = 1e9 bytes read + written per
 * second (the convention volperf uses). Full-line 512-bit stores matter on Zen (triad +40 % here):
 * gcc -O3 -march=native -mprefer-vector-width=512 -fopenmp native_stream.c */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#define REPS 20

static int compare(const void* a, const void* b) {
  const double x = *(const double*)a, y = *(const double*)b;
  return (x > y) - (x < y);
}

static void report(const char* name, double bytes, double* seconds) {
  qsort(seconds, REPS, sizeof *seconds, compare);
  printf("%-6s best %6.1f GB/s  median %6.1f GB/s\n", name, bytes / seconds[0] * 1e-9, bytes / seconds[REPS / 2] * 1e-9);
}

int main(void) {
  const size_t n = (256u << 20) / sizeof(float);
  float *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *c = malloc(n * sizeof *c);
#pragma omp parallel for
  for (size_t i = 0; i < n; ++i) a[i] = 1.0f + (float)(i % 7), b[i] = 2.0f, c[i] = 0.0f;
  double t[REPS], sum = 0;
  for (int r = 0; r < REPS; ++r) {
    float s = 0;
    double t0 = omp_get_wtime();
    /* simd lets the compiler split the sum into vector lanes; a plain reduction is latency-bound. */
#pragma omp parallel for simd reduction(+ : s)
    for (size_t i = 0; i < n; ++i) s += a[i];
    t[r] = omp_get_wtime() - t0;
    sum += s;
  }
  report("read", (double)n * 4, t);
  for (int r = 0; r < REPS; ++r) {
    double t0 = omp_get_wtime();
#pragma omp parallel for
    for (size_t i = 0; i < n; ++i) c[i] = a[i];
    t[r] = omp_get_wtime() - t0;
  }
  report("copy", (double)n * 8, t);
  for (int r = 0; r < REPS; ++r) {
    double t0 = omp_get_wtime();
#pragma omp parallel for
    for (size_t i = 0; i < n; ++i) c[i] = a[i] + 0.375f * b[i];
    t[r] = omp_get_wtime() - t0;
  }
  report("triad", (double)n * 12, t);
  printf("(checksum %g %g)\n", sum, (double)c[n / 2]);
  return 0;
}
