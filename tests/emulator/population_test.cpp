// SPDX-License-Identifier: MIT
// The population file and its sampling (halemu population, docs/patient.md): strict
// parsing with file:line:key messages, reproducible draws inside the bounds, bounded BMI.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "halemu/emu/app/population.hpp"

namespace halemu::emu {
namespace {

const std::string kDir = HALEMU_WORLDS_DIR;

Population Parse(const std::string& params, const std::string& extra = "") {
  return ParsePopulation("name: t\nscenario: clinical-trial.yaml\n" + extra + "parameters:\n" +
                             params,
                         kDir + "/t.yaml");
}

TEST(Population, SameSeedSameWearersOtherSeedOthers) {
  const Population p = LoadPopulation(kDir + "/populations/clinical.yaml");
  const auto a = SampleWearers(p, 20, 1), b = SampleWearers(p, 20, 1), c = SampleWearers(p, 20, 2);
  ASSERT_EQ(a.size(), 20u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].values, b[i].values);
    EXPECT_EQ(a[i].mass_kg, b[i].mass_kg);
  }
  EXPECT_NE(a[0].values, c[0].values);
  // the first wearers do not depend on how many are drawn
  const auto d = SampleWearers(p, 5, 1);
  for (std::size_t i = 0; i < d.size(); ++i) EXPECT_EQ(d[i].values, a[i].values);
}

TEST(Population, DrawsStayInTheirBoundsAndTheMassInItsLimits) {
  const Population p = Parse(
      "  height_m: {uniform: [1.50, 1.88]}\n  bmi: {normal: [25.5, 8.0], bounds: [18, 34]}\n",
      "mass_kg: [45, 100]\n");
  const auto ws = SampleWearers(p, 400, 3);
  double lo = 1e9, hi = -1e9;
  for (const Wearer& w : ws) {
    const double h = WearerValue(p, w, "height_m"), bmi = WearerValue(p, w, "bmi");
    EXPECT_GE(h, 1.50);
    EXPECT_LE(h, 1.88);
    EXPECT_GE(w.mass_kg, 45.0);
    EXPECT_LE(w.mass_kg, 100.0);
    EXPECT_NEAR(w.mass_kg, bmi * h * h, 1e-9);  // the BMI reported is the wearer's
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  EXPECT_LT(lo, 1.52);  // a uniform draw covers its range
  EXPECT_GT(hi, 1.86);
}

TEST(Population, BadInputNamesFileLineAndKey) {
  auto message = [](const std::string& params) {
    try {
      Parse(params);
    } catch (const PopulationError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string unknown = message("  hieght_m: {uniform: [1.5, 1.8]}\n");
  EXPECT_NE(unknown.find("t.yaml:4:"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("parameters.hieght_m: unknown parameter"), std::string::npos) << unknown;
  const std::string range = message("  height_m: {uniform: [1.0, 1.8]}\n");
  EXPECT_NE(range.find("out of range [1.2, 2.2]"), std::string::npos) << range;
  const std::string bounds = message("  bmi: {normal: [25, 4]}\n");
  EXPECT_NE(bounds.find("bounds"), std::string::npos) << bounds;
  EXPECT_THROW(ParsePopulation("name: t\nscenario: nowhere.yaml\nparameters: {bmi: 25}\n",
                               kDir + "/t.yaml"),
               PopulationError);
}

}  // namespace
}  // namespace halemu::emu
