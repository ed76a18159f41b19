// Shared by the two ray-casting kernels: raycast.cl (one ray per work-item, for GPUs) and
// raycast_packet.cl (PACKET rays per work-item in SIMD lanes, for CPU devices such as PoCL, which runs a
// work-group on one thread and does not vectorise across work-items for loops like these).
// Build options choose the variant, so each carries only the code and registers it needs (the thesis's
// occupancy fix, section 4.2.2):
//   MODE_DVR | MODE_MIP | MODE_LOS | MODE_ISO    rendering mode (the packet kernel has no MODE_ISO)
//   SAMPLE_NEAREST (default trilinear)            reconstruction
//   VOXEL_USHORT (default uchar)                  voxel type
//   ERT, ESS, SHADING, COUNTERS                   early ray termination, brick skipping, DVR shading,
//                                                 per-pixel counters
//   BRICK=n, TF_SIZE=n, PACKET=8|16               brick edge, transfer-function entries, lanes
//   SPLIT                                          one part of a sort-last split (below)
// Conventions (src/render/camera.hpp): voxel coordinates with voxel centres on integers, the box
// [0, dims - 1]; rays are parametrised by world length t; samples sit at t_enter + k * dt for
// k = 0..kmax whether or not bricks are skipped, so skipping changes which samples are taken, never where.
// SPLIT: the buffer holds a sub-volume of a whole volume, its voxels org..org + dims - 1 in the whole
// volume's coordinates; the ray, its box [0, whole_dims - 1] and its sample phase (t_enter, dt) are the
// whole volume's, so a sample sits where the unsplit ray has it, and the part takes the samples k whose
// position p lies in its clip region clip_lo <= p < clip_hi (a face of the whole box is open: +-1e30), so
// that each sample of the unsplit ray falls in exactly one part. Positions stay in whole coordinates;
// only the voxel index subtracts org, so the interpolation weights are the unsplit ones, bit for bit.
// The transfer function is a table of TF_SIZE premultiplied, opacity-corrected RGBA entries at values
// i / (TF_SIZE - 1), read at the nearest entry.

#ifdef VOXEL_USHORT
#define VOXEL_SCALE (1.0f / 65535.0f)
#else
#define VOXEL_SCALE (1.0f / 255.0f)
#endif
#ifndef BRICK
#define BRICK 16
#endif
#ifndef TF_SIZE
#define TF_SIZE 4096
#endif

// Must match KernelParams in src/render/renderer.cpp.
typedef struct {
  float dt;             // world length of one step
  float ert_threshold;  // DVR: accumulated opacity that ends a ray
  float noise;          // values below it count as empty (DVR, MIP, LOS)
  float iso;            // iso value (ISO)
  float los_factor;     // LOS: image = los_factor * sum of values
  float mip_max;        // MIP: the volume's maximum; a ray that reaches it cannot grow
  float tf_floor;       // DVR: values below it read transparent table entries (the packet kernel skips the read)
  float pad1;
} params_t;

// Blinn-Phong constants: ambient, diffuse, specular, exponent; iso surfaces are this colour.
#define KA 0.15f
#define KD 0.7f
#define KS 0.25f
#define SHININESS 32
#define ISO_R 0.9f
#define ISO_G 0.85f
#define ISO_B 0.75f

// The volume a sampling function reads: a part's also carries its origin org (SPLIT).
#ifdef SPLIT
#define VOL_ARGS(T) T vol, int4 dims, int4 org
#define VOL vol, dims, org
#else
#define VOL_ARGS(T) T vol, int4 dims
#define VOL vol, dims
#endif

// SPLIT, one ray per work-item (raycast.cl; the packet kernel has its own per-lane version).
#ifdef SPLIT
inline bool in_part(float3 p, float4 clip_lo, float4 clip_hi) {
  return all(p >= clip_lo.xyz) && all(p < clip_hi.xyz);
}

// The samples k0..k1 of the ray (0..kmax on entry) that lie in the part's clip region: first estimated
// from where the ray crosses the region's box, widened by one sample each way, then narrowed by the exact
// test at the sample positions the loop computes (the same expression), so each sample has one owner.
inline void part_range(float3 o, float3 d, float3 inv_d, float t_enter, float t_exit, float dt, float3 box_hi,
                       float4 clip_lo, float4 clip_hi, int* k0, int* k1) {
  const float3 lo = fmax(clip_lo.xyz, 0.0f), hi = fmin(clip_hi.xyz, box_hi);
  const float3 ta = (lo - o) * inv_d, tb = (hi - o) * inv_d;
  const float3 tmin3 = fmin(ta, tb), tmax3 = fmax(ta, tb);
  const float t0 = fmax(fmax(fmax(tmin3.x, tmin3.y), tmin3.z), t_enter);
  const float t1 = fmin(fmin(fmin(tmax3.x, tmax3.y), tmax3.z), t_exit);
  const float kmax = (float)*k1;
  int a = (int)clamp(ceil((t0 - t_enter) / dt) - 1.0f, 0.0f, kmax + 1.0f);
  int b = (int)clamp(floor((t1 - t_enter) / dt) + 1.0f, -1.0f, kmax);
  while (a <= b && !in_part(o + d * (t_enter + a * dt), clip_lo, clip_hi)) ++a;
  while (b >= a && !in_part(o + d * (t_enter + b * dt), clip_lo, clip_hi)) --b;
  *k0 = a;
  *k1 = b;
}
#endif
