// Oblique impacts of a sphere on a wall (validation 2), the Di Renzo & Di Maio (Chem. Eng.
// Sci. 59 (2004) 525) test 6 set: an alumina sphere (R = 2.5 mm, E = 380 GPa, ν = 0.23,
// ρ = 4000 kg/m³, e = 0.98, μ = 0.092; Kharaz et al. 2001) hitting a wall of the same material
// at 3.9 m/s and incidence angles from 5° to 85°.
//  - Gross sliding (tan θ > 7/2 μ(1 + e)): the rigid-body result is exact for any tangential
//    law, v_t2 = v_t1 − μ(1 + e)v_n1 and ω2 = 5μ(1 + e)v_n1/(2R), with e the normal restitution
//    of the same impact.
//  - Sticking and micro-slip (smaller angles): the rebound depends on the tangential
//    compliance (Maw, Barber & Fawcett 1981; Thornton et al. 2011) and has no closed form; the
//    reference is the same model integrated with a 64 times shorter step (converged to < 0.1 %):
//    a check of the step, not of the law, whose sticking branch the kernel tests check alone.
// Tolerance, from the issue: 3 %, of the rigid-body value (sliding) or of the incident
// tangential speed (sticking, where the rebound tangential speed passes through zero).

#include "collision.hpp"
#include "dem/timestep.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>

namespace tubebed {
namespace {

dem::DemSettings kharazSettings() {
    dem::DemSettings s;
    dem::SpeciesSettings sp;
    sp.name = "alumina (Kharaz)";
    sp.diameter = 5e-3;
    sp.density = 4000;
    sp.material = {3.8e11, 0.23, 0.98, 0.092, 0};
    s.species = {sp};
    s.gravity = Vec3::Zero();
    s.max_impact_speed = 3.9;
    s.time_step = s.time_step_fraction * dem::timeStepReport(s).min_hertz_time;
    return s;
}

constexpr Real impact_speed = 3.9;
constexpr Real pi = constants::pi;

testing::CollisionResult impact(const dem::DemSettings& s, Real angle_deg, Real dt) {
    const Real theta = angle_deg * pi / 180;
    testing::CollisionSpec spec{1, 0, impact_speed * std::cos(theta), theta, dt, 2.37};
    return testing::collide(s, spec);
}

TEST(DemOblique, GrossSlidingMatchesTheRigidBodyResult) {
    const auto s = kharazSettings();
    const Real radius = s.species[0].radius();
    const Real mu = s.species[0].material.friction;
    std::printf("dt = %.3g s; %6s %11s %11s %8s %11s %11s %8s\n", s.time_step, "angle",
                "tan(rebound)", "rigid body", "error", "omega R", "rigid body", "error");
    // From 35°: tan θ > 7/2 μ (1 + e) = 0.638 (32.5°) puts every angle in gross sliding.
    for (Real angle : {35.0, 40.0, 45.0, 55.0, 65.0, 75.0, 85.0}) {
        const auto r = impact(s, angle, s.time_step);
        const Real theta = angle * pi / 180;
        const Real v_n1 = impact_speed * std::cos(theta);
        const Real v_t1 = impact_speed * std::sin(theta);
        const Real e = r.restitution;
        const Real v_t2 = v_t1 - mu * (1 + e) * v_n1;
        const Real spin = 2.5 * mu * (1 + e) * v_n1; // ω R
        const Real tan_rebound = r.velocity_after.x() / r.velocity_after.z();
        const Real tan_rigid = v_t2 / (e * v_n1);
        const Real spin_dem = r.omega_after.y() * radius;
        std::printf("        %6.1f %11.5f %11.5f %+7.3f%% %11.5f %11.5f %+7.3f%%\n", angle,
                    tan_rebound, tan_rigid, 100 * (tan_rebound / tan_rigid - 1), spin_dem, spin,
                    100 * (spin_dem / spin - 1));
        EXPECT_NEAR(tan_rebound / tan_rigid, 1, 0.03) << angle << "°";
        EXPECT_NEAR(spin_dem / spin, 1, 0.03) << angle << "°";
        // The normal restitution stays the input's within the 1 % of validation 1.
        EXPECT_NEAR(e / 0.98, 1, 0.01);
    }
}

TEST(DemOblique, StickingRangeMatchesTheConvergedModel) {
    const auto s = kharazSettings();
    const Real radius = s.species[0].radius();
    std::printf("%6s %12s %12s %8s %12s %12s %8s\n", "angle", "v_t2/v_t1", "converged", "diff",
                "wR/v_t1", "converged", "diff");
    // 35° and 40°, just past the transition, are also held to the rigid body above.
    for (Real angle : {5.0, 10.0, 20.0, 30.0, 35.0, 40.0}) {
        const auto r = impact(s, angle, s.time_step);
        const auto ref = impact(s, angle, s.time_step / 64);
        const Real v_t1 = impact_speed * std::sin(angle * pi / 180);
        const Real vt = r.velocity_after.x() / v_t1, vt_ref = ref.velocity_after.x() / v_t1;
        const Real w = r.omega_after.y() * radius / v_t1;
        const Real w_ref = ref.omega_after.y() * radius / v_t1;
        std::printf("%6.1f %12.5f %12.5f %+7.3f%% %12.5f %12.5f %+7.3f%%\n", angle, vt, vt_ref,
                    100 * (vt - vt_ref), w, w_ref, 100 * (w - w_ref));
        EXPECT_NEAR(vt, vt_ref, 0.03) << angle << "°";
        EXPECT_NEAR(w, w_ref, 0.03) << angle << "°";
    }
}

} // namespace
} // namespace tubebed
