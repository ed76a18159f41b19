// One ray per work-item: the GPU variant (and the one iso mode always uses). See raycast_common.h.

#ifdef VOXEL_USHORT
typedef ushort voxel_t;
#else
typedef uchar voxel_t;
#endif

#ifdef VOLUME_IMAGE
// The image path: the volume is a 3D image (R, unorm8 or unorm16, so reads are already 0..1) sampled through
// the texture units. Texel centres sit at i + 0.5 in unnormalised coordinates, voxel centres at i.
#define VOLUME_PARAM __read_only image3d_t
__constant sampler_t volume_linear = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_LINEAR;
__constant sampler_t volume_nearest = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;
inline float sample_volume(VOL_ARGS(VOLUME_PARAM), float3 p) {
#ifdef SPLIT
  p -= convert_float3(org.xyz);  // exact: p and org are multiples of p's last place
#endif
#ifdef SAMPLE_NEAREST
  const int3 i = clamp(convert_int3(p + 0.5f), (int3)(0), dims.xyz - 1);
  return read_imagef(vol, volume_nearest, (int4)(i, 0)).x;
#else
  return read_imagef(vol, volume_linear, (float4)(p + 0.5f, 0.0f)).x;
#endif
}
#else
#define VOLUME_PARAM __global const voxel_t*
// Value at p (voxel coordinates inside the box), normalised to 0..1.
#ifdef SPLIT
#define VOXEL_LO org.xyz  // the part's voxels in whole coordinates
#else
#define VOXEL_LO (int3)(0)
#endif
inline float sample_volume(VOL_ARGS(VOLUME_PARAM), float3 p) {
#ifdef SAMPLE_NEAREST
  const int3 i = clamp(convert_int3(p + 0.5f), VOXEL_LO, VOXEL_LO + dims.xyz - 1) - VOXEL_LO;
  return (float)vol[(i.z * dims.y + i.y) * dims.x + i.x] * VOXEL_SCALE;
#else
  const int3 i = clamp(convert_int3(p), VOXEL_LO, VOXEL_LO + dims.xyz - 2);  // p >= 0 up to rounding: truncation is floor
  const float3 f = p - convert_float3(i);
  const int sy = dims.x, sz = dims.x * dims.y;
  const int3 li = i - VOXEL_LO;
  __global const voxel_t* c = vol + (li.z * sz + li.y * sy + li.x);
  const float c00 = mix((float)c[0], (float)c[1], f.x);
  const float c10 = mix((float)c[sy], (float)c[sy + 1], f.x);
  const float c01 = mix((float)c[sz], (float)c[sz + 1], f.x);
  const float c11 = mix((float)c[sz + sy], (float)c[sz + sy + 1], f.x);
  return mix(mix(c00, c10, f.y), mix(c01, c11, f.y), f.z) * VOXEL_SCALE;
#endif
}
#endif

#if defined(SHADING) || defined(MODE_ISO)
// Central differences one voxel apart, clamped to the box; the gradient in world units.
inline float3 gradient(VOL_ARGS(VOLUME_PARAM), float3 p, float3 inv_spacing) {
#ifdef SPLIT
  // The part's voxels (its ghost margin holds the neighbours the unsplit gradient reads).
  const float3 lo = convert_float3(org.xyz), hi = convert_float3(org.xyz + dims.xyz - 1);
#else
  const float3 lo = (float3)(0.0f), hi = convert_float3(dims.xyz - 1);
#endif
  const float3 e = (float3)(1.0f, 0.0f, 0.0f);
  const float gx = sample_volume(VOL, fmin(p + e.xyz, hi)) - sample_volume(VOL, fmax(p - e.xyz, lo));
  const float gy = sample_volume(VOL, fmin(p + e.yxz, hi)) - sample_volume(VOL, fmax(p - e.yxz, lo));
  const float gz = sample_volume(VOL, fmin(p + e.yzx, hi)) - sample_volume(VOL, fmax(p - e.yzx, lo));
  return (float3)(gx, gy, gz) * 0.5f * inv_spacing;
}

// Blinn-Phong with a headlight (light and viewer at the eye), two-sided. Returns the factor for the
// surface colour (ambient + diffuse) and the specular term; a flat region has no normal and is unlit.
inline float2 blinn_phong(float3 grad, float3 ray_dir) {
  const float len = length(grad);
  if (!(len > 1e-6f)) return (float2)(1.0f, 0.0f);
  float3 n = -grad / len;
  const float3 l = -ray_dir, view = -ray_dir;
  if (dot(n, view) < 0.0f) n = -n;
  const float3 h = normalize(l + view);
  const float diffuse = fmax(dot(n, l), 0.0f);
  const float specular = pown(fmax(dot(n, h), 0.0f), SHININESS);
  return (float2)(KA + KD * diffuse, KS * specular);
}
#endif

__kernel void raycast(VOLUME_PARAM vol, const int4 dims, __global const int* brick_visible,
                      const int4 brick_dims, __global const float4* tf, __global float4* image, const int width,
                      const int height, const float4 eye, const float4 forward, const float4 right,
                      const float4 up, const float4 inv_spacing, const params_t prm, __global uint4* counters,
                      __global uchar* touched
#ifdef SPLIT
                      , const int4 org, const int4 whole_dims, const float4 clip_lo, const float4 clip_hi
#endif
                      ) {
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;

  // Ray through the pixel centre; right and up come scaled by the field of view and aspect.
  const float u = 2.0f * (px + 0.5f) / width - 1.0f, v = 1.0f - 2.0f * (py + 0.5f) / height;
  const float3 dir_world = normalize(forward.xyz + u * right.xyz + v * up.xyz);
  float3 d = dir_world * inv_spacing.xyz;
  // Tiny instead of zero components keep every quantity below finite (fast-math builds assume no inf).
  d = select(d, copysign((float3)(1e-20f), d), isless(fabs(d), (float3)(1e-20f)));
  const float3 inv_d = 1.0f / d;
  const float3 o = eye.xyz;

#ifdef SPLIT
  const float3 box_hi = convert_float3(whole_dims.xyz - 1);
#else
  const float3 box_hi = convert_float3(dims.xyz - 1);
#endif
  const float3 ta = (0.0f - o) * inv_d, tb = (box_hi - o) * inv_d;
  const float3 tmin3 = fmin(ta, tb), tmax3 = fmax(ta, tb);
  const float t_enter = fmax(fmax(fmax(tmin3.x, tmin3.y), tmin3.z), 0.0f);
  const float t_exit = fmin(fmin(tmax3.x, tmax3.y), tmax3.z);

  float4 out = (float4)(0.0f);
  uint n_samples = 0, n_skipped = 0, n_visited = 0, terminated = 0;

  if (t_enter <= t_exit) {
    const float dt = prm.dt;
#ifdef SPLIT
    int k = 0, kmax = (int)((t_exit - t_enter) / dt);
    part_range(o, d, inv_d, t_enter, t_exit, dt, box_hi, clip_lo, clip_hi, &k, &kmax);
#else
    const int kmax = (int)((t_exit - t_enter) / dt);  // samples k = 0..kmax lie inside the box
    int k = 0;
#endif
#if defined(MODE_DVR)
    float4 acc = (float4)(0.0f);
#elif defined(MODE_MIP)
    float vmax = 0.0f;
#elif defined(MODE_LOS)
    float sum = 0.0f;
#elif defined(MODE_ISO)
    float prev = 0.0f;
    bool have_prev = false, hit = false;
    float t_hit = 0.0f;
#endif
    bool done = false;

// The work done for sample k; sets done when the ray can stop.
#if defined(MODE_DVR)
#ifdef SHADING
// The table colour is premultiplied, so the specular term is scaled by the sample's opacity.
#define SHADE(c, p)                                                               \
  if (c.w > 0.0f) {                                                               \
    const float2 light = blinn_phong(gradient(VOL, p, inv_spacing.xyz), dir_world); \
    c.xyz = c.xyz * light.x + c.w * light.y;                                      \
  }
#else
#define SHADE(c, p)
#endif
#ifdef ERT
#define STOP_DVR if (acc.w >= prm.ert_threshold) done = true;
#else
#define STOP_DVR
#endif
#define VISIT(k)                                                               \
  {                                                                            \
    const float3 p = o + d * (t_enter + (k) * dt);                             \
    const float s = sample_volume(VOL, p);                               \
    ++n_samples;                                                               \
    if (s >= prm.noise) {                                                      \
      float4 c = tf[min((int)(s * (TF_SIZE - 1) + 0.5f), TF_SIZE - 1)];        \
      SHADE(c, p)                                                              \
      acc += (1.0f - acc.w) * c;                                               \
      STOP_DVR                                                                 \
    }                                                                          \
  }
#elif defined(MODE_MIP)
#ifdef ERT
#define STOP_MIP if (vmax >= prm.mip_max) done = true;
#else
#define STOP_MIP
#endif
#define VISIT(k)                                               \
  {                                                            \
    const float s = sample_volume(VOL, o + d * (t_enter + (k) * dt)); \
    ++n_samples;                                               \
    if (s >= prm.noise) vmax = fmax(vmax, s);                  \
    STOP_MIP                                                   \
  }
#elif defined(MODE_LOS)
#ifdef ERT
#define STOP_LOS if (sum * prm.los_factor >= 1.0f) done = true;
#else
#define STOP_LOS
#endif
#define VISIT(k)                                               \
  {                                                            \
    const float s = sample_volume(VOL, o + d * (t_enter + (k) * dt)); \
    ++n_samples;                                               \
    if (s >= prm.noise) sum += s;                              \
    STOP_LOS                                                   \
  }
#elif defined(MODE_ISO)
// A sign change of (value - iso) between consecutive samples k - 1 and k is a crossing; the surface
// point is found by linear interpolation between them. The ray always stops at its first crossing.
#define VISIT(k)                                                                       \
  {                                                                                    \
    const float s = sample_volume(VOL, o + d * (t_enter + (k) * dt));            \
    ++n_samples;                                                                       \
    if (have_prev && (prev - prm.iso) * (s - prm.iso) < 0.0f) {                        \
      t_hit = t_enter + ((k) - 1 + (prm.iso - prev) / (s - prev)) * dt;                \
      hit = true;                                                                      \
      done = true;                                                                     \
    }                                                                                  \
    prev = s;                                                                          \
    have_prev = true;                                                                  \
  }
#endif

#ifdef ESS
    // 3D DDA over the brick grid from the entry point; samples are assigned to bricks by their t.
#ifdef SPLIT
    // The part's brick grid starts at its first voxel, and the walk at its first sample.
    const float3 og = o - convert_float3(org.xyz);
    const float3 p_enter = clamp(og + d * (t_enter + k * dt), 0.0f, convert_float3(dims.xyz - 1));
    done = k > kmax;  // the ray takes no sample of this part
#else
    const float3 og = o;
    const float3 p_enter = clamp(o + d * t_enter, 0.0f, box_hi);
#endif
    int3 b = clamp(convert_int3(p_enter * (1.0f / BRICK)), (int3)(0), brick_dims.xyz - 1);
    const int3 bstep = select((int3)(-1), (int3)(1), d > 0.0f);
    const float3 tdelta = fabs(BRICK * inv_d);
    float3 tnext = (convert_float3(b + select((int3)(0), (int3)(1), d > 0.0f)) * BRICK - og) * inv_d;
    while (!done) {
      const float tb = fmin(fmin(tnext.x, tnext.y), tnext.z);
      // Last sample before the brick's exit: t_enter + k * dt < tb.
      const int kend = (int)fmin(ceil((tb - t_enter) / dt) - 1.0f, (float)kmax);
      ++n_visited;
      const int brick = (b.z * brick_dims.y + b.y) * brick_dims.x + b.x;
      if (brick_visible[brick]) {
#ifdef COUNTERS
        if (k <= kend) touched[brick] = 1;  // the working set: bricks that take samples (same-value races are benign)
#endif
#ifdef MODE_ISO
        // Entering after a gap: take the sample before the brick too, so the pair that straddles the
        // brick boundary is tested as it is without skipping.
        if (!have_prev && k > 0) {
          prev = sample_volume(VOL, o + d * (t_enter + (k - 1) * dt));
          have_prev = true;
          ++n_samples;
        }
#endif
        for (; k <= kend && !done; ++k) VISIT(k)
      } else {
#ifdef MODE_ISO
        // Leaving a visible run: the first sample after it completes the last pair.
        if (have_prev && k <= kmax) {
          VISIT(k)
          ++k;
        }
        have_prev = false;
#endif
        ++n_skipped;
        k = max(k, kend + 1);
      }
      if (k > kmax) break;
      // Step into the neighbour across the nearest face.
      if (tnext.x <= tnext.y && tnext.x <= tnext.z) {
        b.x += bstep.x;
        tnext.x += tdelta.x;
      } else if (tnext.y <= tnext.z) {
        b.y += bstep.y;
        tnext.y += tdelta.y;
      } else {
        b.z += bstep.z;
        tnext.z += tdelta.z;
      }
      if (any(b < 0) || any(b >= brick_dims.xyz)) break;
    }
#else
#if defined(SPLIT) && defined(MODE_ISO)
    // The pair that straddles the part's entry plane is this part's: take the sample before it too.
    if (k > 0 && k <= kmax) {
      prev = sample_volume(VOL, o + d * (t_enter + (k - 1) * dt));
      have_prev = true;
      ++n_samples;
    }
#endif
    for (; k <= kmax && !done; ++k) VISIT(k)
#endif
    terminated = done;

#if defined(MODE_DVR)
    out = acc;
#elif defined(MODE_MIP)
    out = (float4)(vmax, vmax, vmax, 1.0f);
#elif defined(MODE_LOS)
    const float g = fmin(sum * prm.los_factor, 1.0f);
    out = (float4)(g, g, g, 1.0f);
#elif defined(MODE_ISO)
    terminated = 0;  // stopping at the surface is what iso rendering does, not an early termination
    if (hit) {
      const float3 p = o + d * t_hit;
      const float2 light = blinn_phong(gradient(VOL, p, inv_spacing.xyz), dir_world);
      out = (float4)((float3)(ISO_R, ISO_G, ISO_B) * light.x + light.y, 1.0f);
    }
#endif
  }
  image[py * width + px] = out;
#ifdef COUNTERS
  counters[py * width + px] = (uint4)(n_samples, terminated, n_skipped, n_visited);
#endif
}
