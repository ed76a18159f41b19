// Render configuration, transfer functions and camera conventions (no device needed).
#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "core/util.hpp"
#include "scene/camera.hpp"
#include "scene/config.hpp"
#include "support.hpp"

using namespace volperf;
using scene::Mode;

TEST_CASE("the default configuration is the issue's comparison setting", "[render]") {
  const scene::RenderConfig c;
  CHECK(c.width == 512);
  CHECK(c.height == 512);
  CHECK(c.step == 1.0);
  CHECK(c.fov_y_deg == 90);
  CHECK(c.distance == 2.0);
  CHECK_FALSE(c.shading);
  CHECK(c.tf.name() == "ramp");
  CHECK(c.mode == Mode::Dvr);
  CHECK(c.brick_size == 16);
  // Eye on the z axis at twice the largest half-extent from the centre.
  const auto cam = scene::make_camera(c, {256, 128, 64}, {1, 1, 1});
  CHECK(cam.eye_world[0] == 0);
  CHECK(cam.eye_world[1] == 0);
  CHECK(cam.eye_world[2] == Approx(255.0));
}

TEST_CASE("configurations round-trip through canonical JSON with a stable hash", "[render]") {
  scene::RenderConfig c;
  c.mode = Mode::Iso;
  c.rotate_y_deg = 12.5;
  c.tf = scene::preset("bone");
  c.noise_threshold = 0.1;
  const auto j = scene::to_json(c);
  const scene::RenderConfig back = scene::from_json(nlohmann::json::parse(scene::canonical_json(c)));
  CHECK(back == c);
  CHECK(scene::config_hash(back) == scene::config_hash(c));
  CHECK(scene::config_hash(c) == util::hex64(util::fnv1a64(scene::canonical_json(c))));
  // Canonical: compact with sorted keys, so equal configurations give byte-equal JSON.
  CHECK_THAT(scene::canonical_json(c), Catch::StartsWith("{\"brick_size\":16,\"distance\":2.0,\"downsample\":1,"));
  scene::RenderConfig d = c;
  d.rotate_y_deg = 13.5;
  CHECK(scene::config_hash(d) != scene::config_hash(c));
  // Missing fields take their defaults.
  CHECK(scene::from_json(nlohmann::json::object()) == scene::RenderConfig{});
}

TEST_CASE("invalid configurations are refused with the field named", "[render]") {
  auto refuses = [](const nlohmann::json& j, const std::string& what) {
    try {
      scene::from_json(j);
      FAIL("accepted " << j.dump());
    } catch (const std::invalid_argument& e) {
      CHECK_THAT(e.what(), Catch::Contains(what));
    }
  };
  refuses({{"colour", 1}}, "unknown render configuration field 'colour'");
  refuses({{"width", "wide"}}, "width must be an integer");
  refuses({{"step", 0}}, "step");
  refuses({{"mode", "xray"}}, "unknown mode 'xray'");
  refuses({{"downsample", 3}}, "downsample");
  refuses({{"tf", {{"points", {{0, 0, 0, 0, 0}}}}}}, "at least 2 control points");
  refuses({{"tf", {{"points", {{0, 0, 0, 0, 0}, {0.5, 2, 0, 0, 0}}}}}}, "0..1");
}

TEST_CASE("the ramp preset is the issue's definition", "[render]") {
  const auto tf = scene::preset("ramp");
  CHECK(tf.evaluate(0.25).a == Approx(0.0));
  CHECK(tf.evaluate(0.2).a == Approx(0.0));
  CHECK(tf.evaluate(0.6).a == Approx(0.2));
  CHECK(tf.evaluate(1.0).a == Approx(0.8));
  CHECK(tf.evaluate(0.8).a == Approx(0.5));
  const auto mid = tf.evaluate(0.5);
  CHECK(mid.r == Approx(1.0));
  CHECK(mid.g == Approx(0.5));
  CHECK(mid.b == Approx(0.3));
  CHECK(tf.evaluate(0.0).r == Approx(0.0));
  CHECK(tf.evaluate(1.0).b == Approx(0.9));
  // Average alpha: 0.35 * 0.1 + 0.4 * 0.5 = 0.235 (trapezoids of the opacity ramp).
  CHECK(tf.average_alpha() == Approx(0.235));
  for (const auto& name : scene::preset_names()) {
    const auto p = scene::preset(name);
    CHECK(p.name() == name);
    CHECK(p.average_alpha() > 0);
    if (name != "ramp") CHECK_FALSE(p == tf);
  }
  CHECK_THROWS_AS(scene::preset("nope"), std::invalid_argument);
}

TEST_CASE("the kernel table is premultiplied and corrected for the step", "[render]") {
  const auto tf = scene::preset("ramp");
  for (double step : {1.0, 0.5, 2.0}) {
    const auto table = tf.kernel_table(scene::kernel_table_size, step);
    const float* last = table.data() + 4 * (scene::kernel_table_size - 1);
    const double a = 1 - std::pow(1 - 0.8, step);
    CHECK(last[3] == Approx(a));
    CHECK(last[0] == Approx(1.0 * a));
    CHECK(last[2] == Approx(0.9 * a));
    CHECK(table[3] == 0.0f);
  }
}

TEST_CASE("transfer-function files: CSV control points, errors name file and line", "[render]") {
  test::TempDir dir;
  const auto good = dir.file("tf.csv");
  test::write_file(good, "# value,r,g,b,a\nvalue,r,g,b,a\n0, 0,0,0, 0\n0.3,1,0,0,0.1  # red\n1,1,1,1,1\n");
  const auto tf = scene::load_transfer_function(good);
  CHECK(tf.points().size() == 3);
  CHECK(tf.evaluate(0.3).r == Approx(1.0));
  CHECK(tf.evaluate(0.65).a == Approx(0.55));
  CHECK(scene::resolve_transfer_function("soft").name() == "soft");

  auto fails = [&](const std::string& content, const std::string& expected) {
    const auto path = dir.file("bad.csv");
    test::write_file(path, content);
    try {
      scene::load_transfer_function(path);
      FAIL("accepted " << content);
    } catch (const Error& e) {
      CHECK(e.kind() == ErrorKind::Input);
      CHECK_THAT(e.what(), Catch::StartsWith(path) && Catch::Contains(expected));
    }
  };
  fails("0,0,0,0,0\n0.5,x,0,0,0\n", ":2: column 'r': 'x' is not a number");
  fails("0,0,0,0,0\n1,0,0,0\n", ":2: 4 fields where 5 are expected (value,r,g,b,a)");
  fails("value,r,g,b,a\n0,0,0,0,0\n1,0,0,0\n", ":3: 4 fields where the header has 5");
  fails("value,r,g,b\n0,0,0,0\n1,0,0,0\n", ":1: expected the 5 columns value,r,g,b,a, the header has 4");
  fails("0,0,0,0,0\n1,0,0,0,1.5\n", ":2: column 'a': '1.5' is outside 0..1");
  fails("0,0,0,0,0\n1,0,0,0,-0.5\n", ":2: column 'a': '-0.5' is outside 0..1");
  fails("0,0,0,0,0\n1,nan,0,0,1\n", ":2: column 'r': 'nan' is not a finite number");
  fails("0,0,0,0,0\n1,0.5x,0,0,1\n", ":2: column 'r': '0.5x' is not a number");
  fails("0,0,0,0,0\n1,0,0,,1\n", ":2: column 'b': empty cell where a number is required");
  fails("0.5,0,0,0,0\n0.2,0,0,0,1\n", ":2: column 'value': values must not decrease");
  fails("# comment\n\n0,0,0,0,0\n   # indented comment\n0.5,0,\"x\",0,0\n", ":5: column 'g': 'x' is not a number");
  fails("0,0,0,0,0\n1,0,0\"x\",0,1\n", ":2: malformed CSV");
  fails("0,0,0,0,0\n1,0,\"0,0,1\n", ":2: unterminated quoted field");
  fails("0,0,0,0,0\n", "at least 2 control points");
  fails("", "at least 2 control points");
  fails("# only a comment\n", "at least 2 control points");

  // CRLF line ends, a header in any case after a comment, quoted cells, a '#' inside quotes is no comment.
  test::write_file(good, "# made on Windows\r\nValue,R,G,B,A\r\n\"0\",0,0,0,0\r\n1,1,1,1,\"1\" # end\r\n");
  const auto crlf = scene::load_transfer_function(good);
  REQUIRE(crlf.points().size() == 2);
  CHECK(crlf.evaluate(0.5).a == Approx(0.5));
  fails("0,0,0,0,0\n1,\"#1\",0,0,1\n", ":2: column 'r': '#1' is not a number");
  try {
    scene::resolve_transfer_function(dir.file("missing.csv"));
    FAIL("a missing file was accepted");
  } catch (const Error& e) {
    CHECK(e.kind() == ErrorKind::Input);
  }
}

TEST_CASE("camera conventions: orbit, projection and rays", "[render]") {
  scene::RenderConfig c;
  c.width = 200;
  c.height = 100;
  const std::array<std::uint32_t, 3> dims{65, 33, 17};
  const auto cam = scene::make_camera(c, dims, {1, 1, 1});
  // The volume centre projects to the image centre; +x to the right, +y up (row 0 is the top).
  const auto centre = cam.project({0, 0, 0});
  CHECK(centre[0] == Approx(100.0));
  CHECK(centre[1] == Approx(50.0));
  CHECK(cam.project({10, 0, 0})[0] > 100);
  CHECK(cam.project({0, 10, 0})[1] < 50);
  // Rays through a pixel pass through what projects there.
  const auto p = cam.project({5, -3, 7});
  const auto d = cam.pixel_direction(p[0] - 0.5, p[1] - 0.5);
  const double t = p[2] / (d[0] * cam.forward[0] + d[1] * cam.forward[1] + d[2] * cam.forward[2]);
  CHECK(cam.eye_world[0] + t * d[0] == Approx(5.0));
  CHECK(cam.eye_world[1] + t * d[1] == Approx(-3.0));
  CHECK(cam.eye_world[2] + t * d[2] == Approx(7.0));
  // Orbiting 90 degrees about y puts the eye on +x; about x by 90 degrees on -y (right-handed).
  c.rotate_y_deg = 90;
  const auto side = scene::make_camera(c, dims, {1, 1, 1});
  CHECK(side.eye_world[0] == Approx(64.0));
  CHECK(side.eye_world[2] == Approx(0.0).margin(1e-9));
  c.rotate_y_deg = 0;
  c.rotate_x_deg = 90;
  const auto top = scene::make_camera(c, dims, {1, 1, 1});
  CHECK(top.eye_world[1] == Approx(-64.0));
  // Voxel and world coordinates: the centre voxel coordinate is (dims - 1) / 2.
  const auto v = cam.world_to_voxel({0, 0, 0});
  CHECK(v[0] == 32.0);
  CHECK(v[2] == 8.0);
}
