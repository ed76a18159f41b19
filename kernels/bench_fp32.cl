// FP32 throughput: FP32_CHAINS independent chains of dependent multiply-adds per work-item on
// VEC = float<WIDTH>. Independent chains hide the FMA latency; the vector type is what a CPU
// runtime such as PoCL turns into SIMD instructions, since it cannot vectorise across work-items
// through the kernel's own loop. With m = 1 and a = 1 each chain counts up exactly (integers below
// 2^24), so the host can check every output; the compiler cannot know m and a and must keep each mad.

#define CHAIN_INIT(k) VEC x##k = seeds[first + k];
#define CHAIN_STEP(k) x##k = mad(x##k, m, a);
#define CHAIN_STORE(k) out[first + k] = x##k;

#if FP32_CHAINS == 4
#define FOR_CHAINS(f) f(0) f(1) f(2) f(3)
#elif FP32_CHAINS == 8
#define FOR_CHAINS(f) f(0) f(1) f(2) f(3) f(4) f(5) f(6) f(7)
#elif FP32_CHAINS == 12
#define FOR_CHAINS(f) f(0) f(1) f(2) f(3) f(4) f(5) f(6) f(7) f(8) f(9) f(10) f(11)
#elif FP32_CHAINS == 16
#define FOR_CHAINS(f) f(0) f(1) f(2) f(3) f(4) f(5) f(6) f(7) f(8) f(9) f(10) f(11) f(12) f(13) f(14) f(15)
#else
#error "FP32_CHAINS must be 4, 8, 12 or 16"
#endif

__kernel void fp32_mad(__global const VEC* restrict seeds, __global VEC* restrict out, const float m, const float a,
                       const int iterations) {
  const size_t first = get_global_id(0) * FP32_CHAINS;
  FOR_CHAINS(CHAIN_INIT)
  for (int i = 0; i < iterations; ++i) {
    FOR_CHAINS(CHAIN_STEP)
  }
  FOR_CHAINS(CHAIN_STORE)
}
