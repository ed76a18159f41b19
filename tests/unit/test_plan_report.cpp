// volperf report summary: the collection report in HTML (opened in headless Chromium), Markdown and JSON.
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <regex>

#include "plan_support.hpp"
#include "store/database.hpp"
#include "support.hpp"

using namespace volperf;
using test::read_file;
using test::run_volperf;

namespace {

const char* chromium = "/usr/bin/chromium";

struct Shell {
  int code;
  std::string out, err;
};

Shell shell(const std::string& command, const test::TempDir& dir) {
  const std::string out = dir.file("shell.out"), err = dir.file("shell.err");
  const int status = std::system((command + " >" + out + " 2>" + err).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(out), read_file(err)};
}

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// Each volume plot must have been laid out with a real size, its axes labelled; errors go into the DOM.
const char* check_script = R"(<script>
(function () {
  var errors = [];
  window.addEventListener('error', function (e) { errors.push(String(e.message)); });
  var figures = document.querySelectorAll('figure.volume-plot');
  var laid_out = 0;
  figures.forEach(function (f) {
    var svg = f.querySelector('svg');
    if (!svg) { errors.push('figure without svg: ' + f.id); return; }
    var box = svg.getBBox();
    var texts = svg.querySelectorAll('text').length, bars = svg.querySelectorAll('rect').length;
    if (box.width > 100 && box.height > 100 && texts > 5 && bars > 3) laid_out++;
    else errors.push('empty plot ' + f.id + ' ' + box.width + 'x' + box.height);
  });
  var pre = document.createElement('pre');
  pre.id = 'volperf-check';
  pre.textContent = JSON.stringify({figures: figures.length, laid_out: laid_out, errors: errors});
  document.body.appendChild(pre);
})();
</script></body>)";

std::string chromium_command(const test::TempDir& dir, const std::string& file, const std::string& extra) {
  const std::string profile = dir.file("chromium-profile");
  std::filesystem::create_directories(profile);
  return std::string("timeout 90 ") + chromium +
         " --headless --no-sandbox --disable-gpu --disable-background-networking --disable-component-update "
         "--disable-sync --no-first-run --user-data-dir=" + profile + " " + extra + " --dump-dom file://" + file;
}

// Exits 77 (CTest: skipped, never passed) where Chromium is missing.
void skip_without_chromium() {
  if (std::filesystem::exists(chromium)) return;
  std::cerr << "SKIPPED: " << chromium << " is not installed (scripts/test installs Debian's chromium when run as root)\n";
  std::exit(77);
}

// The JSON a checking script left in <pre id="volperf-check"> of the DOM Chromium dumped.
nlohmann::json checked_dom(const std::string& dom) {
  std::smatch m;
  REQUIRE(std::regex_search(dom, m, std::regex("<pre id=\"volperf-check\">([^<]*)</pre>")));
  std::string text = m[1];
  for (std::size_t at; (at = text.find("&quot;")) != std::string::npos;) text.replace(at, 6, "\"");
  return nlohmann::json::parse(text);
}

}  // namespace

// Without Chromium this test exits 77, which CTest reports as skipped: its tag is hidden from discovery and
// CMakeLists.txt registers it with SKIP_RETURN_CODE 77.
TEST_CASE("report summary HTML opens in headless Chromium without errors, one plot per volume", "[.][plan][chromium]") {
  skip_without_chromium();
  test::TempDir dir;
  const std::string db = test::four_gpu_collection(dir);
  REQUIRE(run_volperf("--db " + db + " report summary --out " + dir.file("out")).exit_code == 0);
  const std::string html_path = dir.file("out/summary.html");
  const std::string html = read_file(html_path);
  CHECK(count(html, "<figure class=\"volume-plot\"") == 3);

  // The report as it is: no console message of any kind, every plot in the DOM Chromium built.
  const Shell plain = shell(chromium_command(dir, html_path, "--enable-logging=stderr --v=0"), dir);
  REQUIRE(plain.code == 0);
  CHECK(plain.err.find(":CONSOLE") == std::string::npos);
  CHECK(count(plain.out, "<figure class=\"volume-plot\"") == 3);
  CHECK(count(plain.out, "<svg") == count(html, "<svg"));

  // A copy with a checking script appended: every plot laid out with a size, text and bars.
  std::string checked = html;
  checked.replace(checked.rfind("</body>"), 7, check_script);
  test::write_file(dir.file("out/checked.html"), checked);
  const Shell run = shell(chromium_command(dir, dir.file("out/checked.html"), ""), dir);
  REQUIRE(run.code == 0);
  const auto result = checked_dom(run.out);
  CHECK(result["figures"] == 3);
  CHECK(result["laid_out"] == 3);
  CHECK(result["errors"].empty());
}

TEST_CASE("report summary: thesis figures, per-GPU errors, speed vs. error and provenance in every format", "[plan]") {
  test::TempDir dir;
  const std::string db = test::four_gpu_collection(dir), out = " --out " + dir.file("out");
  for (const char* format : {"html", "md", "json"})
    REQUIRE(run_volperf("--db " + db + " report summary --format " + std::string(format) + out).exit_code == 0);
  const std::string html = read_file(dir.file("out/summary.html"));
  CHECK_THAT(html, Catch::StartsWith("<!DOCTYPE html>") && Catch::Contains("thesis Fig. 4.8") &&
                       Catch::Contains("thesis Fig. 4.11") && Catch::Contains("Speed vs. error"));
  CHECK_THAT(html, !Catch::Contains("<script") && !Catch::Contains("https://") && !Catch::Contains("<link"));
  CHECK_THAT(html, Catch::Contains("pocl-cpu (CPU)"));  // a CPU stays labelled as one
  CHECK(count(html, "mean frame time (ms)") == 3);      // every Fig. 4.9 panel has its axis label

  const std::string md = read_file(dir.file("out/summary.md"));
  CHECK_THAT(md, Catch::Contains("## Measured times (thesis Fig. 4.8)") && Catch::Contains("### fuel (64^3)") &&
                     Catch::Contains("### engine (8388608 voxels)") && Catch::Contains("| nearest-gpu |"));
  CHECK_THAT(md, Catch::Contains("| complete |") && Catch::Contains("testhost"));

  const auto j = nlohmann::json::parse(read_file(dir.file("out/summary.json")));
  CHECK(j["measured"].size() == 15);
  REQUIRE(j["logo"].size() >= 5);
  for (const auto& v : j["logo"]) CHECK(v["predictions"].size() == 15);
  CHECK(j["provenance"]["runs"].size() == 5);
  // Measured times come back as stored: the mean of the two configuration medians.
  for (const auto& m : j["measured"])
    if (m["device"] == "pocl-cpu" && m["volume"] == "fuel") CHECK(m["mean_ms"].get<double>() == Approx(40.0));
}

TEST_CASE("report summary with one device says GPU-out validation is impossible, no timings is exit 3", "[plan]") {
  test::TempDir dir;
  const std::string db = test::four_gpu_collection(dir, true);
  const auto r = run_volperf("--db " + db + " report summary --format md --out " + dir.file("out"));
  REQUIRE(r.exit_code == 0);
  const std::string md = read_file(dir.file("out/summary.md"));
  CHECK_THAT(md, Catch::Contains("Leaving one GPU out needs at least two measured devices; this collection has 1"));
  CHECK(count(md, "### ") >= 3 + 2);  // one section per volume (plus the provenance subsections)
  REQUIRE(run_volperf("--db " + db + " report summary --out " + dir.file("out")).exit_code == 0);
  CHECK(count(read_file(dir.file("out/summary.html")), "<figure class=\"volume-plot\"") == 3);

  const std::string empty = dir.file("empty.sqlite");
  REQUIRE(run_volperf("--db " + empty + " db init").exit_code == 0);
  const auto none = run_volperf("--db " + empty + " report summary --out " + dir.file("out"));
  CHECK(none.exit_code == 3);
  CHECK_THAT(none.err, Catch::Contains("no collected ray-caster timings"));
}

// plan --workload --format html: one self-contained page whose price-against-probability chart Chromium lays
// out with a point per fleet. Without Chromium: exit 77 (skipped), as the summary report's test.
TEST_CASE("plan --workload HTML opens in headless Chromium with its chart laid out", "[.][plan][chromium]") {
  skip_without_chromium();
  test::TempDir dir;
  const std::string db = test::four_gpu_collection(dir);
  test::write_file(dir.file("mix.json"),
                   R"({"sessions": [{"name": "ct", "file_size": 16777216, "image": "512x512", "fps": 10, "users": 6},
                                    {"name": "mri", "file_size": 2097152, "image": "256x256", "fps": 20, "users": 3}]})");
  const std::string page = dir.file("mix.html");
  const auto r = run_volperf("--db " + db + " plan --workload " + dir.file("mix.json") + " --format html --out " + page);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string html = read_file(page);
  // Self-contained: nothing fetched (the only URL is the SVG namespace).
  CHECK(html.find("src=") == std::string::npos);
  CHECK(html.find("href=") == std::string::npos);
  const std::size_t points = count(html, "<circle");
  REQUIRE(points > 3);
  std::string checked = html;
  checked.replace(checked.rfind("</body>"), 7, R"(<script>
(function () {
  var errors = [];
  window.addEventListener('error', function (e) { errors.push(String(e.message)); });
  var svg = document.querySelector('figure#chart svg');
  var box = svg ? svg.getBBox() : {width: 0, height: 0};
  var pre = document.createElement('pre');
  pre.id = 'volperf-check';
  pre.textContent = JSON.stringify({width: box.width, height: box.height,
    points: svg ? svg.querySelectorAll('circle').length : 0,
    fleets: document.querySelectorAll('table#fleets tr').length - 1,
    answer: document.getElementById('answer').textContent, errors: errors});
  document.body.appendChild(pre);
})();
</script></body>)");
  test::write_file(dir.file("checked.html"), checked);
  const Shell plain = shell(chromium_command(dir, page, "--enable-logging=stderr --v=0"), dir);
  REQUIRE(plain.code == 0);
  CHECK(plain.err.find(":CONSOLE") == std::string::npos);
  const Shell run = shell(chromium_command(dir, dir.file("checked.html"), ""), dir);
  REQUIRE(run.code == 0);
  const auto result = checked_dom(run.out);
  CHECK(result["width"].get<double>() > 100);
  CHECK(result["height"].get<double>() > 100);
  CHECK(result["points"].get<std::size_t>() == points);
  CHECK(result["fleets"].get<int>() > 3);
  CHECK_THAT(result["answer"].get<std::string>(), Catch::Contains("2 session(s), 9 user(s)"));
  CHECK(result["errors"].empty());
}
