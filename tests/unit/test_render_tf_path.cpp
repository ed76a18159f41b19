// The packet kernel's two ways of reading the transfer function (render/layout.hpp, TfPath): the table and
// the piecewise-linear segments. The segments' terms are the function (checked on the host against
// TransferFunction::evaluate), both paths render what the CPU reference renders, and the renderer chooses
// segments only where they are exact and short.
#include <catch2/catch.hpp>

#include <cmath>
#include <regex>

#include "render/reference.hpp"
#include "render/renderer.hpp"
#include "render_support.hpp"
#include "render_volumes.hpp"
#include "scene/sequence.hpp"

using namespace volperf;
using render::TfPath;
using scene::ControlPoint;
using scene::Mode;

namespace {

// Evaluates the kernel's form (the -D TF_R/G/B/A term lists over `values`) as the kernel does, in double.
scene::Rgba evaluate_terms(const render::TfSegments& t, double s) {
  const auto& v = t.values;
  const double sc = std::clamp(s, double(v[4]), double(v[5]));
  auto hinge = [&](int h) { return h == 0 ? sc - v[4] : std::max(sc - v[5 + h], 0.0); };
  double out[4];
  const char* names[4] = {"TF_R=", "TF_G=", "TF_B=", "TF_A="};
  for (int ch = 0; ch < 4; ++ch) {
    const auto at = t.options.find(names[ch]);
    REQUIRE(at != std::string::npos);
    const std::string list = t.options.substr(at + 5, t.options.find(' ', at) - at - 5);
    out[ch] = v[ch];
    static const std::regex term(R"(([TJ])\((\d+),(\d+)\))");
    for (auto it = std::sregex_iterator(list.begin(), list.end(), term); it != std::sregex_iterator(); ++it) {
      const int a = std::stoi((*it)[2]), d = std::stoi((*it)[3]);
      REQUIRE(d < int(v.size()));
      out[ch] += (*it)[1] == "T" ? v[d] * hinge(a) : (s >= v[a] ? v[d] : 0.0);
    }
    if (list != "TF_NONE") CHECK(std::regex_replace(list, term, "").empty());  // nothing but terms
  }
  return {out[0], out[1], out[2], out[3]};  // the kernel does not clamp: between points in 0..1 it stays there
}

// Random piecewise-linear functions with 2..6 points, steps and flat runs included.
scene::TransferFunction random_function(std::uint64_t seed) {
  scene::Random rng(seed);
  const int n = 2 + int(rng.next() % 5);
  std::vector<double> at;
  for (int i = 0; i < n; ++i) at.push_back(rng.uniform());
  std::sort(at.begin(), at.end());
  if (n > 3 && rng.uniform() < 0.5) at[2] = at[1];  // a step
  std::vector<ControlPoint> points;
  for (double x : at)
    points.push_back({x, rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform() < 0.3 ? 0.0 : rng.uniform()});
  return scene::TransferFunction("random", points);
}

void check_terms(const scene::TransferFunction& tf) {
  const auto t = render::kernel_tf_segments(tf);
  INFO(tf.to_json().dump() << "\n" << t.options);
  CHECK(t.knots <= int(tf.points().size()));
  // Knots are floats: a knot off by its rounding (2^-24 relative) moves a steep segment's value by slope
  // times that. (The table is off by slope x 0.5 / 4095 there.)
  double steepest = 0;
  for (std::size_t p = 0; p + 1 < tf.points().size(); ++p) {
    const auto &a = tf.points()[p], &b = tf.points()[p + 1];
    if (b.value > a.value)
      for (double d : {b.r - a.r, b.g - a.g, b.b - a.b, b.a - a.a}) steepest = std::max(steepest, std::abs(d) / (b.value - a.value));
  }
  const double margin = 1e-5 + steepest * 2e-7;
  for (int i = 0; i <= 2000; ++i) {
    const double s = i / 2000.0;
    // Exactly at a step the table (and TransferFunction::evaluate) may take either side.
    bool at_step = false;
    for (std::size_t p = 0; p + 1 < tf.points().size(); ++p)
      at_step |= tf.points()[p].value == tf.points()[p + 1].value && std::abs(s - tf.points()[p].value) < 1e-6;
    if (at_step) continue;
    const auto want = tf.evaluate(s), got = evaluate_terms(t, s);
    INFO("s " << s);
    CHECK(got.r == Approx(want.r).margin(margin));
    CHECK(got.g == Approx(want.g).margin(margin));
    CHECK(got.b == Approx(want.b).margin(margin));
    CHECK(got.a == Approx(std::min(want.a, 1.0)).margin(margin));
    // The floor: below it the opacity is zero.
    if (s < t.floor) CHECK(want.a == 0.0);
  }
}

}  // namespace

TEST_CASE("the segments' terms are the transfer function", "[render][tf]") {
  for (const auto& name : scene::preset_names()) check_terms(scene::preset(name));
  for (std::uint64_t seed = 1; seed <= 200; ++seed) check_terms(random_function(seed));
  // The ramp (the comparison setting): opacity bends at 0.25 and 0.6, colour at 0.5; nothing else.
  const auto ramp = render::kernel_tf_segments(scene::preset("ramp"));
  CHECK(ramp.knots == 3);
  CHECK(ramp.terms == 7);
  CHECK(ramp.floor == 0.25f);
  const auto opaque = render::kernel_tf_segments(scene::preset("opaque"));  // a step at 0.5 and nothing else
  CHECK(opaque.terms == 1);
  CHECK(opaque.options.find("TF_A=J(") != std::string::npos);
  CHECK(opaque.floor == 0.5f);
  CHECK(render::kernel_tf_segments(scene::TransferFunction("e", {{0, 1, 1, 1, 0.5}, {1, 1, 1, 1, 0.5}})).floor == -1.0f);
  CHECK(render::kernel_tf_segments(scene::TransferFunction("n", {{0, 1, 1, 1, 0}, {1, 1, 1, 1, 0}})).floor > 1.0f);
}

TEST_CASE("the renderer reads segments only where they are exact and short", "[render][tf]") {
  const auto vol = test::wavy_volume({16, 16, 16});
  render::Renderer r(test::render_session(), vol);
  r.packet = 16;
  auto c = test::small_config(Mode::Dvr, 16);
  CHECK(r.tf_path(c) == TfPath::Segments);  // ramp at one sample per voxel
  CHECK(r.build_options(c).find("-D TF_SEGMENTS") != std::string::npos);
  CHECK(r.build_options(c).find("-D TF_PACKED") == std::string::npos);
  auto half = c;
  half.step = 0.5;  // the table holds the opacity correction
  CHECK(r.tf_path(half) == TfPath::Table);
  auto mip = c;
  mip.mode = Mode::Mip;
  CHECK(r.tf_path(mip) == TfPath::Table);
  // A function with more bends than max_kernel_tf_knots reads the table.
  std::vector<ControlPoint> zigzag;
  for (int i = 0; i <= 12; ++i) zigzag.push_back({i / 12.0, 1, 1, 1, i % 2 ? 0.8 : 0.1});
  auto many = c;
  many.tf = scene::TransferFunction("zigzag", zigzag);
  CHECK(render::kernel_tf_segments(many.tf).knots > render::max_kernel_tf_knots);
  CHECK(r.tf_path(many) == TfPath::Table);
  // Few knots but every channel bending at each: more numbers than the kernel's two float16 arguments.
  std::vector<ControlPoint> bends = {{0, 0, 0, 0, 0}};
  for (int i = 0; i <= 5; ++i) bends.push_back({0.2 + 0.16 * i, i % 2 ? 0.9 : 0.1, i % 2 ? 0.2 : 0.8, i % 3 ? 0.5 : 0.1, i ? (i % 2 ? 0.7 : 0.2) : 0.0});
  auto wide = c;
  wide.tf = scene::TransferFunction("bends", bends);
  const auto w = render::kernel_tf_segments(wide.tf);
  CHECK(w.knots <= render::max_kernel_tf_knots);
  CHECK(w.values.size() > render::kernel_tf_values);
  r.tf_path_request = TfPath::Segments;
  CHECK(r.tf_path(wide) == TfPath::Table);
  r.tf_path_request = TfPath::Table;
  CHECK(r.tf_path(c) == TfPath::Table);
  r.tf_path_request = TfPath::Segments;
  CHECK(r.tf_path(half) == TfPath::Table);  // a request cannot make them inexact
  render::Renderer scalar(test::render_session(), vol);
  scalar.packet = 0;
  CHECK(scalar.tf_path(c) == TfPath::Table);
}

TEST_CASE("table and segments render what the CPU reference renders, with and without shading", "[render][tf]") {
  const auto vol = test::wavy_volume({30, 26, 22});
  std::vector<scene::TransferFunction> functions;
  for (const auto& name : scene::preset_names()) functions.push_back(scene::preset(name));
  functions.push_back(random_function(3));
  functions.push_back(random_function(17));
  // At the kernel's capacity: 6 knots, about 20 terms, the second float16 argument (nearly) full.
  std::vector<ControlPoint> full = {{0, 0, 0, 0.5, 0}};
  const double at[] = {0.2, 0.3, 0.45, 0.55, 0.7, 0.85};
  for (int i = 0; i < 6; ++i) full.push_back({at[i], i % 2 ? 0.9 : 0.2, i % 2 ? 0.1 : 0.7, 0.5, i ? 0.1 + 0.12 * i : 0.0});
  full.push_back({1, 0.3, 0.9, 0.5, 0.5});
  functions.push_back(scene::TransferFunction("capacity", full));
  REQUIRE(render::kernel_tf_segments(functions.back()).knots == render::max_kernel_tf_knots);
  REQUIRE(render::kernel_tf_segments(functions.back()).values.size() >= render::kernel_tf_values - 2);
  for (const auto& tf : functions)
    for (bool shading : {false, true}) {
      auto c = test::small_config(Mode::Dvr, 40);
      c.tf = tf;
      c.shading = shading;
      c.rotate_x_deg = 23;
      c.rotate_y_deg = -37;
      c.ert = false;  // the reference has no early termination
      c.ess = shading;
      const auto ref = render::render_reference(vol, c);
      render::Image images[2];
      for (TfPath p : {TfPath::Table, TfPath::Segments}) {
        render::Renderer r(test::render_session(), vol);
        r.packet = 16;
        r.tf_path_request = p;
        INFO(tf.name() << " shading " << shading << " " << render::to_string(p));
        REQUIRE(r.tf_path(c) == p);
        const auto frame = r.render(c);
        REQUIRE(frame.valid);
        const auto d = test::diff(frame.image, ref);
        INFO(d.describe());
        CHECK(d.rmse < test::kRmseTrilinear);
        CHECK(d.max < test::kMaxTrilinear);
        images[int(p)] = frame.image;
      }
      const auto d = test::diff(images[0], images[1]);
      INFO(tf.name() << " shading " << shading << ": table vs segments " << d.describe());
      CHECK(d.max < 2e-3);  // the table's rounding (nearest of 4096 entries, unorm16), nothing more
    }
}
