// `time.dem_dt: auto` and `dem.stiffness_scale` (src/app/simulation.cpp): the automatic step is
// the longest that divides the fluid step into whole sub-steps within the start-up check's
// limit, and the stiffness factor scales that limit as the Hertz time does, factor^(-2/5).

#include "app/simulation.hpp"
#include "config/case.hpp"
#include "dem/timestep.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <string>

namespace tubebed {
namespace {

// The paper's two species; a tube wall of glass so that a wall material is scaled too.
std::string caseText(const std::string& extra) {
    return R"(
mesh:
  spec: {}
species:
  - {name: alumina, diameter: 0.006, density: 3690, youngs_modulus: 300.0e+9, poisson_ratio: 0.21}
  - {name: aluminum, diameter: 0.0048, density: 2760, youngs_modulus: 71.0e+9, poisson_ratio: 0.34}
walls:
  tube: {youngs_modulus: 63.0e+9, poisson_ratio: 0.2}
time:
  end: 1.0
)" + extra;
}

Real limitOf(const config::Case& c) {
    dem::DemSettings settings = app::contactSettingsFor(c);
    settings.time_step = c.time.fluid_dt;
    return dem::timeStepReport(settings).largest_allowed_step;
}

TEST(DemStep, AutomaticIsTheLongestWholeSubStepWithinTheLimit) {
    for (const char* fluid_dt : {"5.0e-4", "2.0e-3", "1.0e-4"})
        for (const char* scale : {"1", "1.0e-3", "1.0e-4"}) {
            SCOPED_TRACE(std::string("fluid_dt ") + fluid_dt + ", stiffness_scale " + scale);
            const config::Case given = config::parseCase(
                caseText(std::string("  fluid_dt: ") + fluid_dt +
                         "\n  dem_dt: auto\ndem:\n  stiffness_scale: " + scale + "\n"),
                "auto.yaml");
            const config::Case c = app::withDemStepResolved(given);
            EXPECT_FALSE(c.time.dem_dt_auto);
            const Real limit = limitOf(c);
            const Real sub_steps = c.time.fluid_dt / c.time.dem_dt;
            EXPECT_NEAR(sub_steps, std::round(sub_steps), 1e-9 * sub_steps);
            EXPECT_LE(c.time.dem_dt, limit);
            // One sub-step fewer would exceed the limit (or there is only one).
            if (std::round(sub_steps) > 1) {
                EXPECT_GT(c.time.fluid_dt / (std::round(sub_steps) - 1), limit);
            }
            // The step passes the check the run makes.
            dem::DemSettings settings = app::contactSettingsFor(c);
            settings.time_step = c.time.dem_dt;
            EXPECT_NO_THROW(dem::checkTimeStep(settings));
        }
}

TEST(DemStep, StiffnessScaleActsAsSofterMaterials) {
    const config::Case real = config::parseCase(caseText(""), "real.yaml");
    const config::Case scaled =
        config::parseCase(caseText("dem:\n  stiffness_scale: 1.0e-3\n"), "scaled.yaml");
    const dem::DemSettings a = app::contactSettingsFor(real);
    const dem::DemSettings b = app::contactSettingsFor(scaled);
    ASSERT_EQ(a.species.size(), b.species.size());
    for (std::size_t s = 0; s < a.species.size(); ++s)
        EXPECT_DOUBLE_EQ(b.species[s].material.youngs_modulus,
                         1e-3 * a.species[s].material.youngs_modulus);
    ASSERT_TRUE(b.walls.tube.has_value());
    EXPECT_DOUBLE_EQ(b.walls.tube->youngs_modulus, 1e-3 * a.walls.tube->youngs_modulus);
    // T_H = 2.87 (m*^2 / (R* Y*^2 v))^(1/5) goes as Y*^(-2/5) for every pair alike, so the
    // limit does too; round-off of the power and the fifth root only.
    EXPECT_NEAR(limitOf(scaled) / limitOf(real), std::pow(1e3, 0.4), 1e-12 * std::pow(1e3, 0.4));
    // The case keeps the materials as given: the factor acts in the contact law only.
    EXPECT_EQ(scaled.species[0].youngs_modulus, 300.0e9);
}

TEST(DemStep, AGivenStepIsLeftAlone) {
    const config::Case c =
        app::withDemStepResolved(config::parseCase(caseText("  dem_dt: 2.5e-6\n"), "x.yaml"));
    EXPECT_EQ(c.time.dem_dt, 2.5e-6);
}

} // namespace
} // namespace tubebed
