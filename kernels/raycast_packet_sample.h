// Shared by raycast_packet.cl: the packet kernel's vector types, volume layouts and sampling (see
// raycast_common.h and raycast_packet.cl); built before the kernel in one program.

// Volume layouts (the host builds them; each buffer has 8 bytes of padding so a word read at the last voxel
// stays inside it). Words are read unaligned (x86 gathers do not care; the packet kernel is for CPUs):
//   plain (default): the voxels as stored, 1 or 2 bytes per voxel. One 32-bit word at a voxel holds it and
//     its +x neighbour, so a trilinear sample is 4 gathers (rows y, y+1 of slices z, z+1).
//   LAYOUT_PAIRS (uint8 only): 2 bytes per voxel, word i = voxel i | its +y neighbour << 8 (the last row
//     repeats itself). One 32-bit word at pair i brings pairs i and i+1: the 2x2 footprint of a slice, so
//     a sample is 2 gathers, at twice the volume's bytes.
// Transfer function: TF_PACKED reads one 64-bit entry per sample (RGBA as unorm16: one gather instead of
// four float gathers, a 32 KB table that stays in L1); otherwise float RGBA (used when the table holds a
// NaN or infinity, which unorm16 cannot carry to the image). TF_SEGMENTS: no table but the function's
// linear segments and steps (render/layout.hpp, kernel_tf_segments), evaluated per sample.

#if PACKET == 16
typedef float16 vf;
typedef int16 vi;
typedef uint16 vu;
#define VF convert_float16
#define AS_VI as_int16
#define VI convert_int16
#define LANES (int16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)
#define GATHER(T, p, i)                                                                                   \
  (T##16)(p[(i).s0], p[(i).s1], p[(i).s2], p[(i).s3], p[(i).s4], p[(i).s5], p[(i).s6], p[(i).s7], p[(i).s8], \
          p[(i).s9], p[(i).sa], p[(i).sb], p[(i).sc], p[(i).sd], p[(i).se], p[(i).sf])
#define GATHER_WORD(b, o)                                                                              \
  (uint16)(WORD_AT(b, (o).s0), WORD_AT(b, (o).s1), WORD_AT(b, (o).s2), WORD_AT(b, (o).s3), WORD_AT(b, (o).s4), \
           WORD_AT(b, (o).s5), WORD_AT(b, (o).s6), WORD_AT(b, (o).s7), WORD_AT(b, (o).s8), WORD_AT(b, (o).s9), \
           WORD_AT(b, (o).sa), WORD_AT(b, (o).sb), WORD_AT(b, (o).sc), WORD_AT(b, (o).sd), WORD_AT(b, (o).se), \
           WORD_AT(b, (o).sf))
typedef ulong16 vul;
#define VU convert_uint16
#define VSTORE vstore16
// any() of a mask by OR-folding halves: the built-in compiles to a chain of per-lane tests here.
#define ANY(m) any_fold8((m).lo | (m).hi)
#elif PACKET == 8
typedef float8 vf;
typedef int8 vi;
typedef uint8 vu;
#define VF convert_float8
#define AS_VI as_int8
#define VI convert_int8
#define LANES (int8)(0, 1, 2, 3, 4, 5, 6, 7)
#define GATHER(T, p, i) (T##8)(p[(i).s0], p[(i).s1], p[(i).s2], p[(i).s3], p[(i).s4], p[(i).s5], p[(i).s6], p[(i).s7])
#define GATHER_WORD(b, o)                                                                              \
  (uint8)(WORD_AT(b, (o).s0), WORD_AT(b, (o).s1), WORD_AT(b, (o).s2), WORD_AT(b, (o).s3), WORD_AT(b, (o).s4), \
          WORD_AT(b, (o).s5), WORD_AT(b, (o).s6), WORD_AT(b, (o).s7))
typedef ulong8 vul;
#define VU convert_uint8
#define VSTORE vstore8
#define ANY(m) any_fold8(m)
#else
#error PACKET must be 8 or 16
#endif
#ifndef TILE_W
#define TILE_W 4  // lanes per image row in a work-item's tile (a power of two)
#endif
#define TILE_H (PACKET / TILE_W)

#ifdef MODE_ISO
#error iso mode uses raycast.cl
#endif

#define INLINE inline __attribute__((always_inline))

#if defined(TF_PACKED) && defined(TF_SEGMENTS)
#error TF_PACKED and TF_SEGMENTS exclude each other
#endif
#ifdef TF_PACKED
typedef ulong tf_entry_t;  // RGBA unorm16, R in the low bits
#else
typedef float tf_entry_t;  // RGBA float, 4 per entry
#endif

// A 32-bit word at any byte offset of the volume buffer.
typedef uint __attribute__((aligned(1))) uint_unaligned;
#define WORD_AT(b, o) (*(__global const uint_unaligned*)((b) + (o)))

INLINE int any_fold8(int8 m) {
  const int4 a = m.lo | m.hi;
  const int2 b = a.lo | a.hi;
  return (b.x | b.y) < 0;
}

INLINE vf lerp(vf a, vf b, vf t) { return fma(t, b - a, a); }

// clamp of an int vector to scalar bounds, with the bounds broadcast first: the same operation, but
// Oclgrind 21.10 (the strict simulator of tests/oclgrind) returns garbage lanes from the (vector, scalar,
// scalar) overloads of integer clamp, min and max, which showed as out-of-bounds gathers there.
#define CLAMP_VI(v, lo, hi) clamp((v), (vi)(lo), (vi)(hi))

INLINE vi voxel_index(int4 dims, vi x, vi y, vi z) { return (z * dims.y + y) * dims.x + x; }
INLINE vf byte_at(vu w, int shift) { return VF((w >> shift) & 0xffu); }

#if defined(LAYOUT_PAIRS) && defined(VOXEL_USHORT)
#error the pairs layout is for uint8 volumes
#endif
#ifdef LAYOUT_PAIRS
#define VOXEL_BYTES 2  // bytes per stored element: a pair
#elif defined(VOXEL_USHORT)
#define VOXEL_BYTES 2
#else
#define VOXEL_BYTES 1
#endif

// Values at (x, y, z) (voxel coordinates inside the box), normalised to 0..1, for every lane.
// SPLIT: positions in whole coordinates, the buffer's voxels from org (raycast_common.h).
INLINE vf sample_packet(VOL_ARGS(__global const uchar*), vf x, vf y, vf z) {
#ifdef SPLIT
  const int lx = org.x, ly = org.y, lz = org.z;
#else
  const int lx = 0, ly = 0, lz = 0;
#endif
  // Positions are clamped to the box before they become indices: lanes that are masked off (a ray that
  // missed, or one past its last sample) may hold positions far outside it, whose conversion to int is
  // undefined (LLVM makes it poison), so clamping the converted index would not keep the gather inside
  // the buffer. For a position in the box the index is the same as convert-then-clamp.
#ifdef SAMPLE_NEAREST
  const vi i = voxel_index(dims, VI(clamp(x + 0.5f, (float)lx, (float)(lx + dims.x - 1))) - lx,
                           VI(clamp(y + 0.5f, (float)ly, (float)(ly + dims.y - 1))) - ly,
                           VI(clamp(z + 0.5f, (float)lz, (float)(lz + dims.z - 1))) - lz);
  const vu w = GATHER_WORD(vol, i * VOXEL_BYTES);
#ifdef VOXEL_USHORT
  return VF(w & 0xffffu) * VOXEL_SCALE;
#else
  return VF(w & 0xffu) * VOXEL_SCALE;
#endif
#else
  const vi ix = VI(clamp(x, (float)lx, (float)(lx + dims.x - 2))), iy = VI(clamp(y, (float)ly, (float)(ly + dims.y - 2))),
           iz = VI(clamp(z, (float)lz, (float)(lz + dims.z - 2)));
  const vf fx = x - VF(ix), fy = y - VF(iy), fz = z - VF(iz);
  const vi base = voxel_index(dims, ix - lx, iy - ly, iz - lz) * VOXEL_BYTES;
  const int sy = dims.x * VOXEL_BYTES, sz = dims.x * dims.y * VOXEL_BYTES;  // row and slice strides in bytes
#ifdef LAYOUT_PAIRS
  // Bytes of a word: (x, y), (x, y+1), (x+1, y), (x+1, y+1).
  const vu w0 = GATHER_WORD(vol, base), w1 = GATHER_WORD(vol, base + sz);
  const vf c0 = lerp(lerp(byte_at(w0, 0), byte_at(w0, 16), fx), lerp(byte_at(w0, 8), byte_at(w0, 24), fx), fy);
  const vf c1 = lerp(lerp(byte_at(w1, 0), byte_at(w1, 16), fx), lerp(byte_at(w1, 8), byte_at(w1, 24), fx), fy);
#else
  const vu w00 = GATHER_WORD(vol, base), w10 = GATHER_WORD(vol, base + sy);
  const vu w01 = GATHER_WORD(vol, base + sz), w11 = GATHER_WORD(vol, base + (sz + sy));
#ifdef VOXEL_USHORT
#define LO(w) VF((w) & 0xffffu)
#define HI(w) VF((w) >> 16)
#else
#define LO(w) byte_at(w, 0)
#define HI(w) byte_at(w, 8)
#endif
  const vf c0 = lerp(lerp(LO(w00), HI(w00), fx), lerp(LO(w10), HI(w10), fx), fy);
  const vf c1 = lerp(lerp(LO(w01), HI(w01), fx), lerp(LO(w11), HI(w11), fx), fy);
#undef LO
#undef HI
#endif
  return lerp(c0, c1, fz) * VOXEL_SCALE;
#endif
}

#ifdef SHADING
// Blinn-Phong with a headlight from central differences, as in raycast.cl; writes the colour factor and
// the specular term per lane.
INLINE void shade_packet(VOL_ARGS(__global const uchar*), float4 inv_spacing, vf x, vf y, vf z, vf rx, vf ry,
                         vf rz, vf* lit, vf* spec) {
#ifdef SPLIT
  // The part's voxels (its ghost margin holds the neighbours the unsplit gradient reads).
  const float lx = org.x, ly = org.y, lz = org.z;
  const float hx = org.x + dims.x - 1, hy = org.y + dims.y - 1, hz = org.z + dims.z - 1;
#else
  const float lx = 0.0f, ly = 0.0f, lz = 0.0f;
  const float hx = dims.x - 1, hy = dims.y - 1, hz = dims.z - 1;
#endif
  const vf gx = (sample_packet(VOL, fmin(x + 1.0f, hx), y, z) - sample_packet(VOL, fmax(x - 1.0f, lx), y, z)) *
                (0.5f * inv_spacing.x);
  const vf gy = (sample_packet(VOL, x, fmin(y + 1.0f, hy), z) - sample_packet(VOL, x, fmax(y - 1.0f, ly), z)) *
                (0.5f * inv_spacing.y);
  const vf gz = (sample_packet(VOL, x, y, fmin(z + 1.0f, hz)) - sample_packet(VOL, x, y, fmax(z - 1.0f, lz))) *
                (0.5f * inv_spacing.z);
  const vf len = sqrt(gx * gx + gy * gy + gz * gz);
  // Light and viewer at the eye: the half vector is the view direction, and two-sided means |n . v|.
  const vf n_dot_v = fabs(gx * rx + gy * ry + gz * rz) / fmax(len, 1e-30f);
  const vi flat = !(len > 1e-6f);
  *lit = select(KA + KD * n_dot_v, (vf)(1.0f), flat);
  vf s = n_dot_v * n_dot_v;  // ^2
  s = s * s;                 // ^4
  s = s * s;                 // ^8
  s = s * s;                 // ^16
  s = s * s;                 // ^32 = SHININESS
  *spec = select(KS * s, (vf)(0.0f), flat);
}
#endif

