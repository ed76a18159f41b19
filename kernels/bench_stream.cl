// Memory-bandwidth kernels (BabelStream-like) over VEC = float<WIDTH>, set with -DVEC=... -DWIDTH=...
// Inputs are never outputs, so every launch does the same work and the host knows the result of the
// last one without replaying the sequence.

__kernel void stream_copy(__global const VEC* restrict a, __global VEC* restrict c) {
  const size_t i = get_global_id(0);
  c[i] = a[i];
}

__kernel void stream_scale(__global const VEC* restrict a, __global VEC* restrict c, const float q) {
  const size_t i = get_global_id(0);
  c[i] = q * a[i];
}

__kernel void stream_add(__global const VEC* restrict a, __global const VEC* restrict b, __global VEC* restrict c) {
  const size_t i = get_global_id(0);
  c[i] = a[i] + b[i];
}

__kernel void stream_triad(__global const VEC* restrict a, __global const VEC* restrict b, __global VEC* restrict c,
                           const float q) {
  const size_t i = get_global_id(0);
  c[i] = a[i] + q * b[i];
}

// Lanes are added pairwise (halves first) so the host can repeat the exact order.
inline float lane_sum(VEC v) {
#if WIDTH == 16
  float8 h8 = v.lo + v.hi;
  float4 h4 = h8.lo + h8.hi;
  float2 h2 = h4.lo + h4.hi;
  return h2.lo + h2.hi;
#elif WIDTH == 8
  float4 h4 = v.lo + v.hi;
  float2 h2 = h4.lo + h4.hi;
  return h2.lo + h2.hi;
#elif WIDTH == 4
  float2 h2 = v.lo + v.hi;
  return h2.lo + h2.hi;
#elif WIDTH == 2
  return v.lo + v.hi;
#else
  return v;
#endif
}

// Read-mostly: each work-item sums READ_FETCH vectors spaced one work-group apart inside its group's
// block, so a group streams one contiguous range and writes a single float per work-item.
__kernel void stream_read(__global const VEC* restrict a, __global float* restrict sums) {
  const size_t group_size = get_local_size(0);
  const size_t base = get_group_id(0) * group_size * READ_FETCH + get_local_id(0);
  VEC s = a[base];
#pragma unroll
  for (int k = 1; k < READ_FETCH; ++k) s += a[base + k * group_size];
  sums[get_global_id(0)] = lane_sum(s);
}
