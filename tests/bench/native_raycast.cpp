// Native ray-caster yardstick for a CPU (not part of volperf, not a test): a hand-vectorised AVX-512 DVR ray
// caster, one 4x4 pixel tile per 16 lanes, OpenMP threads over tiles, written only to measure the machine's
// ceiling for volperf's comparison frame: 90 degree field of view, eye at twice the largest half-extent on +z
// orbiting 1 degree about y per frame, one sample per voxel (samples at t_enter + k, k = 0..kmax, as
// kernels/raycast*.cl), trilinear, the `ramp` transfer function, front to back, NO early termination and
// NO empty-space skipping. It counts the samples it takes so the frame can be checked against
// `volperf render --no-ert --no-ess --json` (samples_per_frame).
//
// Layouts: `pairs` (2 bytes per voxel: each 16-bit word holds voxel (x, y) and (x, y + 1), so one unaligned
// 32-bit gather brings the 2x2 footprint of a z slice: 2 gathers per sample) and `plain` (the voxels as
// stored: 4 gathers of 2 x-neighbours per sample). Transfer function: 256 RGBA8 entries, read with one
// gather (`gather`) or with permutes of the table held in registers (`permute`).
//
// g++ -O3 -march=native -fopenmp -o native_raycast tests/bench/native_raycast.cpp
// OMP_NUM_THREADS=2 ./native_raycast bonsai.raw 256 256 256 [--image 512x512] [--frames 20]
//     [--layout pairs|plain] [--tf gather|permute] [--skip-transparent 0|1]
#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

struct Volume {
  int nx, ny, nz;
  std::vector<std::uint8_t> raw;
  std::vector<std::uint16_t> pairs;  // (x, y) | (x, y + 1) << 8; y + 1 clamped; one pad word at the end
};

// The `ramp` preset of src/scene/transfer_function.cpp, premultiplied, step 1 (no opacity correction), at
// value i / 255, as RGBA8.
std::vector<std::uint32_t> ramp_table() {
  auto lin = [](double v, const double (*p)[2], int n) {
    if (v <= p[0][0]) return p[0][1];
    for (int i = 1; i < n; ++i)
      if (v <= p[i][0]) return p[i - 1][1] + (p[i][1] - p[i - 1][1]) * (v - p[i - 1][0]) / (p[i][0] - p[i - 1][0]);
    return p[n - 1][1];
  };
  const double alpha[4][2] = {{0, 0}, {0.25, 0}, {0.6, 0.2}, {1, 0.8}};
  const double red[3][2] = {{0, 0}, {0.5, 1}, {1, 1}}, green[3][2] = {{0, 0}, {0.5, 0.5}, {1, 1}},
               blue[3][2] = {{0, 0}, {0.5, 0.3}, {1, 0.9}};
  std::vector<std::uint32_t> t(256);
  for (int i = 0; i < 256; ++i) {
    const double v = i / 255.0, a = lin(v, alpha, 4);
    auto q = [](double x) { return std::uint32_t(std::lround(std::clamp(x, 0.0, 1.0) * 255)); };
    t[i] = q(lin(v, red, 3) * a) | q(lin(v, green, 3) * a) << 8 | q(lin(v, blue, 3) * a) << 16 | q(a) << 24;
  }
  return t;
}

inline __m512 lerp(__m512 a, __m512 b, __m512 t) { return _mm512_fmadd_ps(t, _mm512_sub_ps(b, a), a); }
inline __m512 byte_f(__m512i w, int shift) {
  return _mm512_cvtepi32_ps(_mm512_and_si512(_mm512_srli_epi32(w, shift), _mm512_set1_epi32(0xff)));
}

// 16 lanes of the 256-entry table by index: 8 two-register permutes on the low 5 bits, then a blend tree.
inline __m512i tf_permute(const __m512i* t, __m512i i) {
  __m512i p[8];
  for (int m = 0; m < 8; ++m) p[m] = _mm512_permutex2var_epi32(t[2 * m], i, t[2 * m + 1]);
  const __mmask16 b5 = _mm512_test_epi32_mask(i, _mm512_set1_epi32(32)),
                  b6 = _mm512_test_epi32_mask(i, _mm512_set1_epi32(64)),
                  b7 = _mm512_test_epi32_mask(i, _mm512_set1_epi32(128));
  for (int m = 0; m < 4; ++m) p[m] = _mm512_mask_blend_epi32(b5, p[2 * m], p[2 * m + 1]);
  for (int m = 0; m < 2; ++m) p[m] = _mm512_mask_blend_epi32(b6, p[2 * m], p[2 * m + 1]);
  return _mm512_mask_blend_epi32(b7, p[0], p[1]);
}

struct Frame {
  float ox, oy, oz, fwd[3], right[3], up[3];  // eye in voxel coordinates; tan(fov/2) = 1, right scaled by the aspect
};

Frame make_frame(const Volume& v, double rotate_y_deg, double aspect) {
  const double half = 0.5 * (std::max({v.nx, v.ny, v.nz}) - 1.0), a = rotate_y_deg * M_PI / 180;
  const double c = std::cos(a), s = std::sin(a);
  Frame f;
  f.ox = float(s * 2 * half + 0.5 * (v.nx - 1)), f.oy = float(0.5 * (v.ny - 1)), f.oz = float(c * 2 * half + 0.5 * (v.nz - 1));
  const double fwd[3] = {-s, 0, -c}, right[3] = {c, 0, -s}, up[3] = {0, 1, 0};
  for (int i = 0; i < 3; ++i) f.fwd[i] = float(fwd[i]), f.right[i] = float(right[i] * aspect), f.up[i] = float(up[i]);
  return f;
}

// skip_below: the first table entry with non-zero opacity; a step whose 16 lanes all read entries below it
// leaves out the table read and compositing (as volperf's packet kernel does; 0 = never skip).
template <bool Pairs, bool Permute>
std::uint64_t render(const Volume& v, const Frame& f, int w, int h, const std::uint32_t* tf, int skip_below, float* image) {
  std::uint64_t samples = 0;
  const int tiles_x = (w + 3) / 4, tiles = tiles_x * ((h + 3) / 4);
#pragma omp parallel for schedule(dynamic, 4) reduction(+ : samples)
  for (int tile = 0; tile < tiles; ++tile) {
    __m512i table[16];
    for (int j = 0; j < 16; ++j) table[j] = _mm512_loadu_si512(tf + 16 * j);
    const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3);
    const __m512i row = _mm512_setr_epi32(0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3);
    const __m512i px = _mm512_add_epi32(_mm512_set1_epi32(tile % tiles_x * 4), lane);
    const __m512i py = _mm512_add_epi32(_mm512_set1_epi32(tile / tiles_x * 4), row);
    const __mmask16 live = _mm512_cmplt_epi32_mask(px, _mm512_set1_epi32(w)) & _mm512_cmplt_epi32_mask(py, _mm512_set1_epi32(h));
    const __m512 half = _mm512_set1_ps(0.5f);
    const __m512 u = _mm512_sub_ps(_mm512_div_ps(_mm512_mul_ps(_mm512_set1_ps(2), _mm512_add_ps(_mm512_cvtepi32_ps(px), half)), _mm512_set1_ps(float(w))), _mm512_set1_ps(1));
    const __m512 vv = _mm512_sub_ps(_mm512_set1_ps(1), _mm512_div_ps(_mm512_mul_ps(_mm512_set1_ps(2), _mm512_add_ps(_mm512_cvtepi32_ps(py), half)), _mm512_set1_ps(float(h))));
    __m512 d[3], inv[3], o[3] = {_mm512_set1_ps(f.ox), _mm512_set1_ps(f.oy), _mm512_set1_ps(f.oz)};
    for (int a = 0; a < 3; ++a)
      d[a] = _mm512_fmadd_ps(vv, _mm512_set1_ps(f.up[a]), _mm512_fmadd_ps(u, _mm512_set1_ps(f.right[a]), _mm512_set1_ps(f.fwd[a])));
    const __m512 len = _mm512_sqrt_ps(_mm512_fmadd_ps(d[0], d[0], _mm512_fmadd_ps(d[1], d[1], _mm512_mul_ps(d[2], d[2]))));
    const float hi[3] = {float(v.nx - 1), float(v.ny - 1), float(v.nz - 1)};
    __m512 t_enter = _mm512_setzero_ps(), t_exit = _mm512_set1_ps(3e38f);
    for (int a = 0; a < 3; ++a) {
      d[a] = _mm512_div_ps(d[a], len);
      const __mmask16 tiny = _mm512_cmplt_ps_mask(_mm512_abs_ps(d[a]), _mm512_set1_ps(1e-20f));
      d[a] = _mm512_mask_mov_ps(d[a], tiny, _mm512_set1_ps(1e-20f));
      inv[a] = _mm512_div_ps(_mm512_set1_ps(1), d[a]);
      const __m512 ta = _mm512_mul_ps(_mm512_sub_ps(_mm512_setzero_ps(), o[a]), inv[a]);
      const __m512 tb = _mm512_mul_ps(_mm512_sub_ps(_mm512_set1_ps(hi[a]), o[a]), inv[a]);
      t_enter = _mm512_max_ps(t_enter, _mm512_min_ps(ta, tb));
      t_exit = _mm512_min_ps(t_exit, _mm512_max_ps(ta, tb));
    }
    const __mmask16 hit = live & _mm512_cmp_ps_mask(t_enter, t_exit, _CMP_LE_OQ);
    const __m512i kmax = _mm512_cvttps_epi32(_mm512_max_ps(_mm512_sub_ps(t_exit, t_enter), _mm512_setzero_ps()));
    samples += std::uint64_t(_mm512_mask_reduce_add_epi32(hit, _mm512_add_epi32(kmax, _mm512_set1_epi32(1))));
    const __m512i xmax = _mm512_set1_epi32(v.nx - 2), ymax = _mm512_set1_epi32(v.ny - 2), zmax = _mm512_set1_epi32(v.nz - 2);
    const __m512i sy = _mm512_set1_epi32(v.nx), sz = _mm512_set1_epi32(v.nx * v.ny);
    const __m512 inv255 = _mm512_set1_ps(1.0f / 255);
    __m512 acc_r = _mm512_setzero_ps(), acc_g = acc_r, acc_b = acc_r, acc_a = acc_r;
    __m512i k = _mm512_setzero_si512();
    for (__mmask16 active = hit; active; active &= _mm512_cmple_epi32_mask(k, kmax)) {
      const __m512 t = _mm512_add_ps(t_enter, _mm512_cvtepi32_ps(k));  // dt = 1
      const __m512 x = _mm512_fmadd_ps(d[0], t, o[0]), y = _mm512_fmadd_ps(d[1], t, o[1]), z = _mm512_fmadd_ps(d[2], t, o[2]);
      const __m512i ix = _mm512_min_epi32(_mm512_max_epi32(_mm512_cvttps_epi32(x), _mm512_setzero_si512()), xmax);
      const __m512i iy = _mm512_min_epi32(_mm512_max_epi32(_mm512_cvttps_epi32(y), _mm512_setzero_si512()), ymax);
      const __m512i iz = _mm512_min_epi32(_mm512_max_epi32(_mm512_cvttps_epi32(z), _mm512_setzero_si512()), zmax);
      const __m512 fx = _mm512_sub_ps(x, _mm512_cvtepi32_ps(ix)), fy = _mm512_sub_ps(y, _mm512_cvtepi32_ps(iy)),
                   fz = _mm512_sub_ps(z, _mm512_cvtepi32_ps(iz));
      const __m512i base = _mm512_add_epi32(_mm512_add_epi32(_mm512_mullo_epi32(iz, sz), _mm512_mullo_epi32(iy, sy)), ix);
      __m512 s0, s1;
      if constexpr (Pairs) {  // bytes: (x, y), (x, y + 1), (x + 1, y), (x + 1, y + 1)
        const __m512i w0 = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), active, base, v.pairs.data(), 2);
        const __m512i w1 = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), active, _mm512_add_epi32(base, sz), v.pairs.data(), 2);
        s0 = lerp(lerp(byte_f(w0, 0), byte_f(w0, 16), fx), lerp(byte_f(w0, 8), byte_f(w0, 24), fx), fy);
        s1 = lerp(lerp(byte_f(w1, 0), byte_f(w1, 16), fx), lerp(byte_f(w1, 8), byte_f(w1, 24), fx), fy);
      } else {  // bytes 0, 1: (x, .), (x + 1, .); the raw array has 4 bytes of padding
        const __m512i z0 = _mm512_setzero_si512();
        const __m512i w00 = _mm512_mask_i32gather_epi32(z0, active, base, v.raw.data(), 1);
        const __m512i w10 = _mm512_mask_i32gather_epi32(z0, active, _mm512_add_epi32(base, sy), v.raw.data(), 1);
        const __m512i w01 = _mm512_mask_i32gather_epi32(z0, active, _mm512_add_epi32(base, sz), v.raw.data(), 1);
        const __m512i w11 = _mm512_mask_i32gather_epi32(z0, active, _mm512_add_epi32(base, _mm512_add_epi32(sz, sy)), v.raw.data(), 1);
        s0 = lerp(lerp(byte_f(w00, 0), byte_f(w00, 8), fx), lerp(byte_f(w10, 0), byte_f(w10, 8), fx), fy);
        s1 = lerp(lerp(byte_f(w01, 0), byte_f(w01, 8), fx), lerp(byte_f(w11, 0), byte_f(w11, 8), fx), fy);
      }
      const __m512 s = lerp(s0, s1, fz);  // 0..255
      const __m512i entry = _mm512_min_epi32(_mm512_cvttps_epi32(_mm512_add_ps(s, half)), _mm512_set1_epi32(255));
      k = _mm512_add_epi32(k, _mm512_set1_epi32(1));
      if (!(active & _mm512_cmpge_epi32_mask(entry, _mm512_set1_epi32(skip_below)))) continue;
      __m512i c;
      if constexpr (Permute) c = tf_permute(table, entry);
      else c = _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), active, entry, tf, 4);
      const __m512 wgt = _mm512_maskz_mul_ps(active, _mm512_sub_ps(_mm512_set1_ps(1), acc_a), inv255);
      acc_r = _mm512_fmadd_ps(wgt, byte_f(c, 0), acc_r);
      acc_g = _mm512_fmadd_ps(wgt, byte_f(c, 8), acc_g);
      acc_b = _mm512_fmadd_ps(wgt, byte_f(c, 16), acc_b);
      acc_a = _mm512_fmadd_ps(wgt, byte_f(c, 24), acc_a);
    }
    alignas(64) float out[4][16];
    _mm512_store_ps(out[0], acc_r), _mm512_store_ps(out[1], acc_g), _mm512_store_ps(out[2], acc_b), _mm512_store_ps(out[3], acc_a);
    for (int l = 0; l < 16; ++l) {
      const int x = tile % tiles_x * 4 + l % 4, y = tile / tiles_x * 4 + l / 4;
      if (x < w && y < h)
        for (int ch = 0; ch < 4; ++ch) image[(std::size_t(y) * w + x) * 4 + ch] = out[ch][l];
    }
  }
  return samples;
}

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr, "native_raycast: %s\nusage: native_raycast RAW NX NY NZ [--image WxH] [--frames N] "
               "[--layout pairs|plain] [--tf gather|permute] [--skip-transparent 0|1] [--out IMAGE.f32]\n", why);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) usage("missing arguments");
  Volume v{std::atoi(argv[2]), std::atoi(argv[3]), std::atoi(argv[4]), {}, {}};
  int w = 512, h = 512, frames = 20;
  std::string layout = "pairs", tf_mode = "permute", out;
  bool skip = false;
  for (int i = 5; i + 1 < argc; i += 2) {
    const std::string a = argv[i], b = argv[i + 1];
    if (a == "--image") { if (std::sscanf(b.c_str(), "%dx%d", &w, &h) != 2) usage("--image WxH"); }
    else if (a == "--frames") frames = std::atoi(b.c_str());
    else if (a == "--layout") layout = b;
    else if (a == "--tf") tf_mode = b;
    else if (a == "--out") out = b;
    else if (a == "--skip-transparent") skip = b == "1";
    else usage(("unknown option " + a).c_str());
  }
  if (v.nx < 2 || v.ny < 2 || v.nz < 2 || frames < 1 || w < 1 || h < 1) usage("bad dimensions, image or frames");
  const std::size_t n = std::size_t(v.nx) * v.ny * v.nz;
  FILE* file = std::fopen(argv[1], "rb");
  if (!file) usage((std::string("cannot open ") + argv[1]).c_str());
  v.raw.resize(n + 4);
  if (std::fread(v.raw.data(), 1, n, file) != n) usage((std::string(argv[1]) + ": shorter than NX*NY*NZ bytes").c_str());
  std::fclose(file);
  if (layout == "pairs") {
    v.pairs.resize(n + 2);
    for (int z = 0; z < v.nz; ++z)
      for (int y = 0; y < v.ny; ++y)
        for (int x = 0; x < v.nx; ++x) {
          const std::size_t i = (std::size_t(z) * v.ny + y) * v.nx + x;
          v.pairs[i] = std::uint16_t(v.raw[i] | v.raw[i + (y + 1 < v.ny ? v.nx : 0)] << 8);
        }
  } else if (layout != "plain") usage("--layout pairs|plain");
  if (tf_mode != "gather" && tf_mode != "permute") usage("--tf gather|permute");
  const auto tf = ramp_table();
  int first = 0;
  while (first < 256 && (tf[first] >> 24) == 0) ++first;
  const int skip_below = skip ? first : 0;
  std::vector<float> image(std::size_t(w) * h * 4);
  auto frame = [&](int f) {
    const Frame fr = make_frame(v, f, double(w) / h);
    const bool pairs = layout == "pairs", perm = tf_mode == "permute";
    return pairs ? (perm ? render<true, true>(v, fr, w, h, tf.data(), skip_below, image.data()) : render<true, false>(v, fr, w, h, tf.data(), skip_below, image.data()))
                 : (perm ? render<false, true>(v, fr, w, h, tf.data(), skip_below, image.data()) : render<false, false>(v, fr, w, h, tf.data(), skip_below, image.data()));
  };
  frame(0);  // warm-up
  std::vector<double> ms;
  std::uint64_t samples = 0;
  for (int f = 0; f < frames; ++f) {
    const double t0 = omp_get_wtime();
    samples += frame(f);
    ms.push_back((omp_get_wtime() - t0) * 1e3);
    if (f == 0 && !out.empty()) {
      FILE* o = std::fopen(out.c_str(), "wb");
      if (!o || std::fwrite(image.data(), sizeof(float), image.size(), o) != image.size()) usage("cannot write --out");
      std::fclose(o);
    }
  }
  const double total_ms = [&] { double s = 0; for (double x : ms) s += x; return s; }();
  std::sort(ms.begin(), ms.end());
  std::printf("native_raycast %s %dx%dx%d %dx%d layout %s (%d bytes/voxel) tf %s skip-transparent %d threads %d frames %d\n",
              argv[1], v.nx, v.ny, v.nz, w, h, layout.c_str(), layout == "pairs" ? 2 : 1, tf_mode.c_str(), int(skip),
              omp_get_max_threads(), frames);
  std::printf("samples_per_frame %.0f median_ms %.3f min_ms %.3f max_ms %.3f gsamples_per_s %.4f\n", double(samples) / frames,
              ms[ms.size() / 2], ms.front(), ms.back(), double(samples) / (total_ms * 1e-3) * 1e-9);
  return 0;
}
