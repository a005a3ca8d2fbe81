// Normal impacts through DemSystem (validation 1): particle-particle (both species and the
// mixed pair) and particle-wall at 0.05, 0.2 and 1 m/s, at the default step fraction of the
// shortest Hertz time: restitution against the damping law's exact value (and the input e),
// contact duration and peak force of elastic impacts against Hertz theory.

#include "collision.hpp"
#include "dem/contact/kinematics.hpp"
#include "dem_test_setup.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <numbers>

namespace tubebed {
namespace {

struct PairCase {
    int a, b; // b = 0: bottom wall
    const char* name;
};
const PairCase pair_cases[] = {{1, 1, "alumina-alumina"},
                               {2, 2, "aluminum-aluminum"},
                               {1, 2, "alumina-aluminum"},
                               {1, 0, "alumina-wall"},
                               {2, 0, "aluminum-wall"}};
const Real impact_speeds[] = {0.05, 0.2, 1.0};
// Where the contact starts within a step changes the error: four phases, the worst must pass.
const Real entry_phases[] = {0.1, 0.35, 0.6, 0.85};

// Effective constants of a case, as the test computes them independently of DemSystem.
void effective(const dem::DemSettings& s, const PairCase& c, Real& m, Real& r, Real& y) {
    const auto& a = s.species[static_cast<std::size_t>(c.a - 1)];
    const auto& b = c.b == 0 ? a : s.species[static_cast<std::size_t>(c.b - 1)];
    y = 1 / ((1 - a.material.poisson_ratio * a.material.poisson_ratio) / a.material.youngs_modulus +
             (1 - b.material.poisson_ratio * b.material.poisson_ratio) / b.material.youngs_modulus);
    m = c.b == 0 ? a.mass() : a.mass() * b.mass() / (a.mass() + b.mass());
    r = c.b == 0 ? a.radius() : a.radius() * b.radius() / (a.radius() + b.radius());
}

TEST(DemRestitution, NormalImpactsReturnTheLawsRestitution) {
    const Real e_input = 0.5;
    const dem::DemSettings s = testing::paperSettings(e_input, 0.5);
    // β from e as docs/models.md 3.1 writes it, here rather than by the code under test.
    const Real log_e = std::log(e_input);
    const Real beta = log_e / std::sqrt(log_e * log_e + std::numbers::pi * std::numbers::pi);
    EXPECT_NEAR(dem::restitutionBeta(e_input), beta, 1e-15);
    const Real e_law = testing::exactLawRestitution(beta);
    std::printf("restitution: input e = %.4f, exact value of the damping law = %.5f "
                "(dt = %.3g s = %.3g of the shortest T_H at 1 m/s)\n",
                e_input, e_law, s.time_step, s.time_step_fraction);
    std::printf("%-18s %6s %9s %10s %10s %7s\n", "pair", "v", "e_dem", "vs e_law", "vs e_input",
                "steps");
    for (const auto& c : pair_cases)
        for (Real v : impact_speeds)
            for (Real phase : entry_phases) {
                testing::CollisionSpec spec{c.a, c.b, v, 0, s.time_step, 2 + phase};
                const auto r = testing::collide(s, spec);
                const Real error_law = r.restitution / e_law - 1;
                std::printf("%-18s %6.2f %9.5f %+9.3f%% %+9.3f%% %7d %5.2f\n", c.name, v,
                            r.restitution, 100 * error_law, 100 * (r.restitution / e_input - 1),
                            r.contact_steps, phase);
                // Validation 1: within 1 % of the exact value of the law (the law is not exact).
                EXPECT_NEAR(error_law, 0, 0.01) << c.name << " at " << v << " m/s";
            }
}

TEST(DemRestitution, ElasticImpactsMatchHertzDurationAndPeakForce) {
    const dem::DemSettings s = testing::paperSettings(1.0, 0.5);
    std::printf("%-18s %6s %11s %9s %11s %9s %7s\n", "pair", "v", "t_c (s)", "error", "F_max (N)",
                "error", "steps");
    for (const auto& c : pair_cases)
        for (Real v : impact_speeds)
            for (Real phase : entry_phases) {
                testing::CollisionSpec spec{c.a, c.b, v, 0, s.time_step, 2 + phase};
                const auto r = testing::collide(s, spec);
                Real m, rad, y;
                effective(s, c, m, rad, y);
                const auto h = testing::hertzImpact(m, rad, y, v);
                const Real error_t = r.duration / h.duration - 1;
                const Real error_f = r.peak_force / h.peak_force - 1;
                std::printf("%-18s %6.2f %11.4e %+8.3f%% %11.4e %+8.3f%% %7d\n", c.name, v,
                            r.duration, 100 * error_t, r.peak_force, 100 * error_f,
                            r.contact_steps);
                // Validation 1: duration and peak force within 1 % of Hertz theory.
                EXPECT_NEAR(error_t, 0, 0.01) << c.name << " at " << v << " m/s";
                EXPECT_NEAR(error_f, 0, 0.01) << c.name << " at " << v << " m/s";
                // e = 1: the rebound speed equals the impact speed to the same 1 %.
                EXPECT_NEAR(r.restitution, 1, 0.01);
            }
}

// At the case files' default step, 0.1 of the shortest Hertz time (dem.time_step_fraction, as
// LIGGGHTS users take it; the paper's 1e-6 s is 0.085 of it): the errors the schema documents
// for it. The restitution's error comes from the δ^{1/4} damping's onset and end, which a step of
// a tenth of the contact cannot resolve, and it swings with the phase at which the contact
// starts. The schema gives the worst of these 60 impacts rounded up, 5 % (4.8 % measured, for
// the shortest contact: alumina on alumina at 1 m/s, 10 steps), and 1 % for the elastic
// contact time and peak force, as at the 0.02 that holds the restitution within 1 %.
TEST(DemRestitution, AtTheCaseFilesDefaultStepTheErrorsStayAsDocumented) {
    dem::DemSettings s = testing::paperSettings(0.5, 0.5);
    s.time_step_fraction = 0.1;
    s.time_step = s.time_step_fraction * dem::timeStepReport(s).min_hertz_time;
    const Real e_law = testing::exactLawRestitution(dem::restitutionBeta(0.5));
    dem::DemSettings elastic = testing::paperSettings(1.0, 0.5);
    elastic.time_step = s.time_step;
    Real worst_t = 0, worst_f = 0;
    for (Real v : impact_speeds) {
        Real worst_e = 0;
        for (const auto& c : pair_cases)
            for (Real phase : entry_phases) {
                const testing::CollisionSpec spec{c.a, c.b, v, 0, s.time_step, 2 + phase};
                const auto damped = testing::collide(s, spec);
                const auto hertz = testing::collide(elastic, spec);
                Real m, rad, y;
                effective(elastic, c, m, rad, y);
                const auto h = testing::hertzImpact(m, rad, y, v);
                worst_e = std::max(worst_e, std::abs(damped.restitution / e_law - 1));
                worst_t = std::max(worst_t, std::abs(hertz.duration / h.duration - 1));
                worst_f = std::max(worst_f, std::abs(hertz.peak_force / h.peak_force - 1));
            }
        std::printf("at 0.1 T_H (dt = %.3g s), %.2f m/s: worst restitution error %.2f %%\n",
                    s.time_step, v, 100 * worst_e);
        EXPECT_LE(worst_e, 0.05) << v << " m/s";
    }
    std::printf("at 0.1 T_H: worst contact time error %.2f %%, peak force %.2f %%\n", 100 * worst_t,
                100 * worst_f);
    EXPECT_LE(worst_t, 0.01);
    EXPECT_LE(worst_f, 0.01);
}

// A wall of its own material (glass-like: softer and more elastic than alumina): the impact
// takes the mixed pair's constants, e = the mean of the two (0.5 and 0.9: the law's exact value
// for 0.7) and E* of the two materials in series, so the Hertz duration at zero damping
// changes by exactly the ratio of (m² / (r E*²))^(1/5) against the alumina wall; 1 % as
// validation 1 (the step resolves the contact at 0.02 T_H).
TEST(DemRestitution, AWallOfItsOwnMaterialTakesTheMixedConstants) {
    dem::DemSettings s = testing::paperSettings(0.5, 0.5);
    const dem::MaterialSettings glass{63.0e9, 0.22, 0.9, 0.2, 0.0};
    s.walls.bottom = glass;
    const Real e_law = testing::exactLawRestitution(dem::restitutionBeta(0.5 * (0.5 + 0.9)));
    for (Real v : impact_speeds) {
        testing::CollisionSpec spec{1, 0, v, 0, s.time_step, 2.37};
        const auto r = testing::collide(s, spec);
        std::printf("alumina on a glass wall at %.2f m/s: e = %.5f (law %.5f)\n", v, r.restitution,
                    e_law);
        EXPECT_NEAR(r.restitution / e_law - 1, 0, 0.01) << v << " m/s";
    }
    dem::DemSettings elastic_own = testing::paperSettings(1.0, 0.5);
    dem::DemSettings elastic_glass = elastic_own;
    elastic_glass.walls.bottom = dem::MaterialSettings{63.0e9, 0.22, 1.0, 0.2, 0.0};
    const testing::CollisionSpec spec{1, 0, 0.2, 0, elastic_own.time_step, 2.37};
    const auto own = testing::collide(elastic_own, spec);
    const auto on_glass = testing::collide(elastic_glass, spec);
    const auto& alumina = elastic_own.species[0].material;
    const auto star = [&](const dem::MaterialSettings& wall) {
        return 1 / ((1 - alumina.poisson_ratio * alumina.poisson_ratio) / alumina.youngs_modulus +
                    (1 - wall.poisson_ratio * wall.poisson_ratio) / wall.youngs_modulus);
    };
    // T_H ∝ E*^(-2/5) at the same mass, radius and speed.
    const Real expected = std::pow(star(alumina) / star(*elastic_glass.walls.bottom), 0.4);
    EXPECT_NEAR(on_glass.duration / own.duration / expected - 1, 0, 0.01)
        << on_glass.duration << " s against " << own.duration << " s";
}

} // namespace
} // namespace tubebed
