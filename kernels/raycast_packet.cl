// PACKET rays per work-item, one per SIMD lane, for CPU devices (see raycast_common.h). A work-item
// covers a tile of TILE_W x (PACKET / TILE_W) pixels; lanes keep their own ray state (sample index, brick, DDA)
// under masks, and the loops run while any lane is active. The maths is that of raycast.cl.
//
// Types, layouts and sampling: raycast_packet_sample.h.

#ifdef SPLIT
INLINE vi in_part_packet(vf x, vf y, vf z, float4 lo, float4 hi) {
  return (x >= lo.x) & (y >= lo.y) & (z >= lo.z) & (x < hi.x) & (y < hi.y) & (z < hi.z);
}

// Per lane, the samples k0..k1 (0..kmax on entry) in the part's clip region: estimated from the region's
// box, widened by one sample each way, narrowed by the exact test at the loop's own sample positions (as
// part_range in raycast.cl).
INLINE void part_range_packet(float ox, float oy, float oz, vf dx, vf dy, vf dz, vf ix, vf iy, vf iz, vf t_enter,
                              vf t_exit, float dt, float3 box_hi, float4 clip_lo, float4 clip_hi, vi hit, vi* k0,
                              vi* k1) {
  const float3 lo = fmax(clip_lo.xyz, 0.0f), hi = fmin(clip_hi.xyz, box_hi);
  const vf ax = (lo.x - ox) * ix, bx = (hi.x - ox) * ix, ay = (lo.y - oy) * iy, by = (hi.y - oy) * iy,
           az = (lo.z - oz) * iz, bz = (hi.z - oz) * iz;
  const vf t0 = fmax(fmax(fmax(fmin(ax, bx), fmin(ay, by)), fmin(az, bz)), t_enter);
  const vf t1 = fmin(fmin(fmin(fmax(ax, bx), fmax(ay, by)), fmax(az, bz)), t_exit);
  const vf kmax = VF(*k1);
  vi a = VI(clamp(ceil((t0 - t_enter) / dt) - 1.0f, (vf)(0.0f), kmax + 1.0f));
  vi b = VI(clamp(floor((t1 - t_enter) / dt) + 1.0f, (vf)(-1.0f), kmax));
#define OUTSIDE(kk)                                                                                          \
  (~in_part_packet(fma(dx, fma(VF(kk), (vf)(dt), t_enter), (vf)(ox)), fma(dy, fma(VF(kk), (vf)(dt), t_enter), (vf)(oy)), \
                   fma(dz, fma(VF(kk), (vf)(dt), t_enter), (vf)(oz)), clip_lo, clip_hi))
  vi m = hit & (a <= b) & OUTSIDE(a);
  while (ANY(m)) {
    a -= m;  // true lanes are -1
    m &= (a <= b) & OUTSIDE(a);
  }
  m = hit & (b >= a) & OUTSIDE(b);
  while (ANY(m)) {
    b += m;
    m &= (b >= a) & OUTSIDE(b);
  }
#undef OUTSIDE
  *k0 = select(a, (vi)(0), ~hit);
  *k1 = select(b, (vi)(-1), ~hit);
}
#endif

__kernel void raycast_packet(__global const uchar* vol, const int4 dims, __global const int* brick_visible,
                             const int4 brick_dims, __global const tf_entry_t* tf, __global float4* image,
                             const int width, const int height, const float4 eye, const float4 forward,
                             const float4 right, const float4 up, const float4 inv_spacing, const params_t prm,
                             __global uint4* counters, __global uchar* touched, const float16 tf_v0,
                             const float16 tf_v1
#ifdef SPLIT
                             , const int4 org, const int4 whole_dims, const float4 clip_lo, const float4 clip_hi
#endif
                             ) {
  const vi lane = LANES;
  const vi px = (int)get_global_id(0) * TILE_W + (lane & (TILE_W - 1));
  const vi py = (int)get_global_id(1) * TILE_H + lane / TILE_W;
  const vi live = (px < width) & (py < height);

  // Rays through the pixel centres; right and up come scaled by the field of view and aspect.
  const vf u = 2.0f * (VF(px) + 0.5f) / width - 1.0f, v = 1.0f - 2.0f * (VF(py) + 0.5f) / height;
  vf rx = forward.x + u * right.x + v * up.x, ry = forward.y + u * right.y + v * up.y,
     rz = forward.z + u * right.z + v * up.z;
  const vf inv_len = rsqrt(rx * rx + ry * ry + rz * rz);
  rx *= inv_len;
  ry *= inv_len;
  rz *= inv_len;
  vf dx = rx * inv_spacing.x, dy = ry * inv_spacing.y, dz = rz * inv_spacing.z;
  // Tiny instead of zero components keep every quantity below finite (fast-math builds assume no inf).
  dx = select(dx, copysign((vf)(1e-20f), dx), isless(fabs(dx), (vf)(1e-20f)));
  dy = select(dy, copysign((vf)(1e-20f), dy), isless(fabs(dy), (vf)(1e-20f)));
  dz = select(dz, copysign((vf)(1e-20f), dz), isless(fabs(dz), (vf)(1e-20f)));
  const vf ix = 1.0f / dx, iy = 1.0f / dy, iz = 1.0f / dz;
  const float ox = eye.x, oy = eye.y, oz = eye.z;
#ifdef SPLIT
  const float hx = whole_dims.x - 1, hy = whole_dims.y - 1, hz = whole_dims.z - 1;  // the whole volume's box
  const float ogx = ox - org.x, ogy = oy - org.y, ogz = oz - org.z;  // the eye in the part's grid
  const float gx = dims.x - 1, gy = dims.y - 1, gz = dims.z - 1;
#else
  const float hx = dims.x - 1, hy = dims.y - 1, hz = dims.z - 1;
  const float ogx = ox, ogy = oy, ogz = oz, gx = hx, gy = hy, gz = hz;
#endif

  const vf ax = -ox * ix, bx_ = (hx - ox) * ix, ay = -oy * iy, by_ = (hy - oy) * iy, az = -oz * iz, bz_ = (hz - oz) * iz;
  const vf t_enter = fmax(fmax(fmax(fmin(ax, bx_), fmin(ay, by_)), fmin(az, bz_)), 0.0f);
  const vf t_exit = fmin(fmin(fmax(ax, bx_), fmax(ay, by_)), fmax(az, bz_));
  const vi hit = live & (t_enter <= t_exit);
  const float dt = prm.dt;
  const vi kmax = VI(fmax(t_exit - t_enter, 0.0f) / dt);

  vi active = hit, k = 0;
#ifdef SPLIT
  vi kmax_part = kmax;
  part_range_packet(ox, oy, oz, dx, dy, dz, ix, iy, iz, t_enter, t_exit, dt, (float3)(hx, hy, hz), clip_lo, clip_hi,
                    hit, &k, &kmax_part);
#define KMAX kmax_part
  active &= k <= KMAX;
#else
#define KMAX kmax
#endif
  vi n_samples = 0, n_skipped = 0, n_visited = 0, stopped = 0;
#if defined(MODE_DVR)
  vf acc_r = 0.0f, acc_g = 0.0f, acc_b = 0.0f, acc_a = 0.0f;
#elif defined(MODE_MIP)
  vf vmax = 0.0f;
#elif defined(MODE_LOS)
  vf sum = 0.0f;
#endif

#ifdef ESS
  // Per-lane 3D DDA over the brick grid from the entry point; samples are assigned to bricks by their t.
  const float inv_brick = 1.0f / BRICK;
#ifdef SPLIT
  const vf t_walk = fma(VF(k), (vf)(dt), t_enter);  // the walk starts at the part's first sample
#else
  const vf t_walk = t_enter;
#endif
  vi bx = CLAMP_VI(VI(clamp(ogx + dx * t_walk, 0.0f, gx) * inv_brick), 0, brick_dims.x - 1);
  vi by = CLAMP_VI(VI(clamp(ogy + dy * t_walk, 0.0f, gy) * inv_brick), 0, brick_dims.y - 1);
  vi bz = CLAMP_VI(VI(clamp(ogz + dz * t_walk, 0.0f, gz) * inv_brick), 0, brick_dims.z - 1);
  const vi pos_x = dx > 0.0f, pos_y = dy > 0.0f, pos_z = dz > 0.0f;  // -1 where the ray goes up the axis
  const vi sx = select((vi)(-1), (vi)(1), pos_x), sy = select((vi)(-1), (vi)(1), pos_y),
           sz = select((vi)(-1), (vi)(1), pos_z);
  const vf tdx = fabs(BRICK * ix), tdy = fabs(BRICK * iy), tdz = fabs(BRICK * iz);
  vf tnx = (VF(bx - pos_x) * BRICK - ogx) * ix;  // t where the ray leaves the brick along x
  vf tny = (VF(by - pos_y) * BRICK - ogy) * iy;
  vf tnz = (VF(bz - pos_z) * BRICK - ogz) * iz;
  // Last sample index inside the current brick (t_enter + k * dt < brick exit), and its visibility.
#define BRICK_END() VI(fmin(ceil((fmin(fmin(tnx, tny), tnz) - t_enter) / dt) - 1.0f, VF(KMAX)))
#define BRICK_INDEX()                                                                                       \
  ((CLAMP_VI(bz, 0, brick_dims.z - 1) * brick_dims.y + CLAMP_VI(by, 0, brick_dims.y - 1)) * brick_dims.x + \
   CLAMP_VI(bx, 0, brick_dims.x - 1))
#define BRICK_VISIBLE() (GATHER(int, brick_visible, BRICK_INDEX()) != 0)
#ifdef COUNTERS
  // The working set: flags the bricks of lanes in mask m, which stand in a visible brick with a sample to take.
#define MARK_TOUCHED(m)                                   \
  if (ANY(m)) {                                           \
    int mark[PACKET], brick[PACKET];                      \
    VSTORE((m), 0, mark);                                 \
    VSTORE(BRICK_INDEX(), 0, brick);                      \
    for (int l = 0; l < PACKET; ++l)                      \
      if (mark[l]) touched[brick[l]] = 1;                 \
  }
#else
#define MARK_TOUCHED(m)
#endif
  vi kend = BRICK_END();
  {
    const vi skip = active & ~BRICK_VISIBLE();
#ifdef SPLIT
    k = select(k, max(k, kend + 1), skip);
#else
    k = select(k, kend + 1, skip);
#endif
    n_skipped -= skip;
    n_visited -= active;
    MARK_TOUCHED(active & ~skip & (k <= kend) & (k <= KMAX))
  }
#endif

  while (true) {
    active &= k <= KMAX;
#ifdef ESS
    // Lanes past their brick move on until they stand in a visible brick with a sample left, or leave.
    vi need = active & (k > kend);
    while (ANY(need)) {
      const vi step_x = need & (tnx <= tny) & (tnx <= tnz);
      const vi step_y = need & ~step_x & (tny <= tnz);
      const vi step_z = need & ~step_x & ~step_y;
      bx += sx & step_x;
      by += sy & step_y;
      bz += sz & step_z;
      tnx = select(tnx, tnx + tdx, step_x);
      tny = select(tny, tny + tdy, step_y);
      tnz = select(tnz, tnz + tdz, step_z);
      const vi left = need & ((bx < 0) | (by < 0) | (bz < 0) | (bx >= brick_dims.x) | (by >= brick_dims.y) |
                              (bz >= brick_dims.z));
      active &= ~left;
      need &= ~left;
      kend = select(kend, BRICK_END(), need);
      const vi skip = need & ~BRICK_VISIBLE();
      k = select(k, max(k, kend + 1), skip);
      n_skipped -= skip;
      n_visited -= need;
      active &= ~(need & (k > KMAX));
      const vi stepped = need;
      need &= active & (k > kend);
      MARK_TOUCHED(stepped & active & ~need)
    }
#endif
    if (!ANY(active)) break;

    const vf t = fma(VF(k), (vf)(dt), t_enter);
    const vf x = fma(dx, t, (vf)(ox)), y = fma(dy, t, (vf)(oy)), z = fma(dz, t, (vf)(oz));
    const vf s = sample_packet(VOL, x, y, z);
    n_samples -= active;
    const vi counts = active & (s >= prm.noise);
#if defined(MODE_DVR)
#ifdef TF_SEGMENTS
    // The transfer function evaluated from its piecewise-linear form instead of read from a table: no
    // gather, one operation per hinge and per term (render/layout.hpp, kernel_tf_segments; the host
    // chooses it at one sample per voxel, where the table holds no opacity correction). Lanes below the
    // first opaque value skip it.
    const vi above = counts & (s >= prm.tf_floor);
    if (ANY(above)) {
// The numbers come as two by-value arguments (read once per work-group, not per work-item).
#define TFV(i) ((i) < 16 ? tf_v0[(i) & 15] : tf_v1[(i) & 15])
#define TF_NONE
      const vf sc = clamp(s, TFV(4), TFV(5));
      const vf tf_h0 = sc - TFV(4);
#define H(i, k) const vf tf_h##i = fmax(sc - TFV(k), 0.0f);  // hinge i at knot value TFV(k)
      TF_HINGES
#undef H
#define T(h, d) +tf_h##h * TFV(d)
#define J(k, d) +select((vf)(0.0f), (vf)(TFV(d)), s >= TFV(k))
      // Between control points in 0..1 the opacity stays in 0..1 (to float rounding), and lanes not above
      // the floor get no weight below, so neither a clamp nor a select is needed.
      const vf a = (vf)(TFV(3)) TF_A;
      const vi visible = above;
      vf cr = ((vf)(TFV(0)) TF_R) * a, cg = ((vf)(TFV(1)) TF_G) * a, cb = ((vf)(TFV(2)) TF_B) * a;  // premultiplied, as the table
#undef T
#undef J
#undef TF_NONE
#undef TFV
#elif defined(TF_PACKED)
    // Lanes below the table's transparent floor read entries of zero opacity: when no lane is above it,
    // the read is left out (every sample is still taken; this is not empty-space skipping).
    const vi above = counts & (s >= prm.tf_floor);
    if (ANY(above)) {
      const vi entry = CLAMP_VI(VI(fma(s, (vf)(TF_SIZE - 1), (vf)(0.5f))), 0, TF_SIZE - 1);
      const vul q = GATHER(ulong, tf, entry);
      const vu lo = VU(q), hi = VU(q >> 32);
      const vf a = select((vf)(0.0f), VF(hi >> 16) * (1.0f / 65535.0f), above);
      const vi visible = above & (hi > 0xffffu);
      vf cr = VF(lo & 0xffffu) * (1.0f / 65535.0f), cg = VF(lo >> 16) * (1.0f / 65535.0f),
         cb = VF(hi & 0xffffu) * (1.0f / 65535.0f);
#else
    const vi entry = CLAMP_VI(VI(fma(s, (vf)(TF_SIZE - 1), (vf)(0.5f))), 0, TF_SIZE - 1) * 4;
    const vf a = select((vf)(0.0f), GATHER(float, tf, entry + 3), counts);
    // A bit test rather than a > 0: fast-math compares may drop NaN, which must reach the image.
    const vi visible = counts & (AS_VI(a) != 0);
    if (ANY(visible)) {  // the colour is only fetched when some lane composites something
      vf cr = GATHER(float, tf, entry), cg = GATHER(float, tf, entry + 1), cb = GATHER(float, tf, entry + 2);
#endif
#ifdef SHADING
      vf lit, spec;
      shade_packet(VOL, inv_spacing, x, y, z, rx, ry, rz, &lit, &spec);
      cr = fma(cr, lit, a * spec);
      cg = fma(cg, lit, a * spec);
      cb = fma(cb, lit, a * spec);
#endif
      const vf w = select((vf)(0.0f), 1.0f - acc_a, visible);
      acc_r = fma(w, cr, acc_r);
      acc_g = fma(w, cg, acc_g);
      acc_b = fma(w, cb, acc_b);
      acc_a = fma(w, a, acc_a);
    }
#ifdef ERT
    const vi stop = active & (acc_a >= prm.ert_threshold);
#endif
#elif defined(MODE_MIP)
    vmax = select(vmax, fmax(vmax, s), counts);
#ifdef ERT
    const vi stop = active & (vmax >= prm.mip_max);
#endif
#elif defined(MODE_LOS)
    sum += select((vf)(0.0f), s, counts);
#ifdef ERT
    const vi stop = active & (sum * prm.los_factor >= 1.0f);
#endif
#endif
#ifdef ERT
    stopped |= stop;
    active &= ~stop;
#endif
    k -= active;  // the next sample for lanes still going
  }

#if defined(MODE_DVR)
  const vf out_r = acc_r, out_g = acc_g, out_b = acc_b, out_a = acc_a;
#elif defined(MODE_MIP)
  const vf out_r = select((vf)(0.0f), vmax, hit), out_g = out_r, out_b = out_r, out_a = select((vf)(0.0f), (vf)(1.0f), hit);
#elif defined(MODE_LOS)
  const vf out_r = select((vf)(0.0f), fmin(sum * prm.los_factor, 1.0f), hit), out_g = out_r, out_b = out_r,
           out_a = select((vf)(0.0f), (vf)(1.0f), hit);
#endif
  float pr[PACKET], pg[PACKET], pb[PACKET], pa[PACKET];  // lanes to pixels
  VSTORE(out_r, 0, pr);
  VSTORE(out_g, 0, pg);
  VSTORE(out_b, 0, pb);
  VSTORE(out_a, 0, pa);
#ifdef COUNTERS
  int ns[PACKET], nt[PACKET], nk[PACKET], nv[PACKET];
  VSTORE(n_samples, 0, ns);
  VSTORE(stopped & 1, 0, nt);
  VSTORE(n_skipped, 0, nk);
  VSTORE(n_visited, 0, nv);
#endif
  const int x0 = get_global_id(0) * TILE_W, y0 = get_global_id(1) * TILE_H;
  for (int l = 0; l < PACKET; ++l) {
    const int x = x0 + l % TILE_W, y = y0 + l / TILE_W;
    if (x < width && y < height) {
      image[y * width + x] = (float4)(pr[l], pg[l], pb[l], pa[l]);
#ifdef COUNTERS
      counters[y * width + x] = (uint4)(ns[l], nt[l], nk[l], nv[l]);
#endif
    }
  }
}
