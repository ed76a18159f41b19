// OLS accuracy against the NIST StRD certified values (tests/data/nist, see its README).
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>

#include "model/ols.hpp"
#include "model_support.hpp"

using volperf::model::fit_ols;
using volperf::test::digits;

namespace {

struct Certified {
  std::vector<double> coefficients, std_errors;
  double residual_sd = 0, r_squared = 0;
};

Certified certified(const std::string& name) {
  std::ifstream in(std::string(VOLPERF_TEST_DATA) + "/nist/" + name + ".certified.json");
  REQUIRE(in);
  const auto j = nlohmann::json::parse(in);
  return {j["coefficients"].get<std::vector<double>>(), j["std_errors"].get<std::vector<double>>(),
          j["residual_sd"].get<double>(), j["r_squared"].get<double>()};
}

// Every certified figure must agree to at least `wanted` significant digits.
void check_nist(const std::string& name, double wanted) {
  const auto data = volperf::test::read_regression(std::string(VOLPERF_TEST_DATA) + "/nist/" + name + ".csv");
  const auto c = certified(name);
  const auto fit = fit_ols(data.x, data.y, data.names);
  REQUIRE(fit.coefficients.size() == Eigen::Index(c.coefficients.size()));
  CHECK(fit.rank == fit.coefficients.size());
  for (std::size_t j = 0; j < c.coefficients.size(); ++j) {
    INFO(name << " coefficient " << j << ": " << fit.coefficients[Eigen::Index(j)] << " vs " << c.coefficients[j]);
    CHECK(digits(fit.coefficients[Eigen::Index(j)], c.coefficients[j]) >= wanted);
    INFO(name << " std error " << j << ": " << fit.std_errors[Eigen::Index(j)] << " vs " << c.std_errors[j]);
    CHECK(digits(fit.std_errors[Eigen::Index(j)], c.std_errors[j]) >= wanted);
  }
  INFO(name << " residual sd " << fit.residual_sd << " R^2 " << fit.r_squared);
  CHECK(digits(fit.residual_sd, c.residual_sd) >= wanted);
  CHECK(digits(fit.r_squared, c.r_squared) >= wanted);
}

}  // namespace

TEST_CASE("OLS matches NIST Longley to 10 significant digits", "[model]") { check_nist("longley", 10); }

TEST_CASE("OLS matches NIST Pontius to 10 significant digits", "[model]") { check_nist("pontius", 10); }

TEST_CASE("OLS matches NIST Wampler1 to 8 significant digits", "[model]") { check_nist("wampler1", 8); }
