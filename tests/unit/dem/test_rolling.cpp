// The constant-torque rolling resistance (docs/models.md; Ai et al. 2011, model A) against the
// rigid-body result: a sphere rolling without slip on the floor under gravity, resisted by
// M_r = μ_r R |F_n| (F_n = m g), decelerates at a = μ_r m g R² / (I + m R²) = (5/7) μ_r g for a
// solid sphere (I = (2/5) m R²), until it stops at t_s = 7 v0 / (5 μ_r g).

#include "dem_test_setup.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <vector>

namespace tubebed {
namespace {

struct RollingRun {
    std::vector<Real> time, speed, spin_speed; // v_x and R ω_y of the sphere
    Real friction_ratio = 0;                   // the largest |F_t| / |F_n| seen
};

RollingRun rollOnTheFloor(Real rolling_friction, Real v0, Real duration) {
    dem::DemSettings s = testing::paperSettings(0.5, 0.5);
    s.gravity = Vec3(0, 0, -9.81);
    s.rolling_model = "constant_torque";
    for (auto& sp : s.species)
        sp.material.rolling_friction = rolling_friction;
    const dem::TubeWalls walls{0.0127, 0.0, 0.45};
    particles::ParticleStore store;
    const auto& alumina = s.species[0];
    const Real r = alumina.radius();
    // At the static Hertz overlap under its weight, so that the normal force starts near m g.
    const Real y_star = alumina.material.youngs_modulus /
                        (2 * (1 - alumina.material.poisson_ratio * alumina.material.poisson_ratio));
    const Real weight = alumina.mass() * 9.81;
    const Real rest_overlap = std::pow(3 * weight / (4 * y_star * std::sqrt(r)), 2.0 / 3.0);
    particles::NewParticle p =
        testing::particleOf(s, 1, 0, Vec3(0, 0, r - rest_overlap), Vec3(v0, 0, 0));
    p.omega = Vec3(0, v0 / r, 0); // no slip: the contact point, at −R ẑ, is at rest
    store.addOwned(p);
    dem::DemSystem dem(s, walls, store);
    dem.initialize();
    RollingRun run;
    const auto steps = static_cast<long>(std::llround(duration / s.time_step));
    const long every = std::max(1L, steps / 200);
    for (long n = 1; n <= steps; ++n) {
        dem.step();
        const Vec3& f = store.force[0];
        const Real normal = f.z() + weight; // the floor's push: the force sum less the weight
        if (normal > 0.5 * weight)
            run.friction_ratio = std::max(run.friction_ratio, std::abs(f.x()) / normal);
        if (n % every == 0) {
            run.time.push_back(static_cast<Real>(n) * s.time_step);
            run.speed.push_back(store.velocity[0].x());
            run.spin_speed.push_back(r * store.omega[0].y());
        }
    }
    return run;
}

// Least-squares slope of y(t) over the samples with t in [t0, t1].
Real slope(const std::vector<Real>& t, const std::vector<Real>& y, Real t0, Real t1) {
    Real n = 0, st = 0, sy = 0, stt = 0, sty = 0;
    for (std::size_t k = 0; k < t.size(); ++k)
        if (t[k] >= t0 && t[k] <= t1) {
            n += 1;
            st += t[k];
            sy += y[k];
            stt += t[k] * t[k];
            sty += t[k] * y[k];
        }
    EXPECT_GE(n, 50) << "too few samples in the fit window";
    return (n * sty - st * sy) / (n * stt - st * st);
}

TEST(DemRolling, ConstantTorqueDeceleratesARollingSphereAtFiveSeventhsOfMuRG) {
    const Real mu_r = 0.05, v0 = 0.05, g = 9.81;
    const Real expected = -(5.0 / 7.0) * mu_r * g;
    const Real stop_time = v0 / -expected;
    // Up to 60 % of the stop: well before the spin reverses, where the constant-torque model
    // rocks a sphere at rest.
    const RollingRun run = rollOnTheFloor(mu_r, v0, 0.6 * stop_time);
    // The fit starts after 10 % of the stop, past the contact's start-up transient (the normal
    // and tangential springs settle within a few Hertz times, about 1e-5 s).
    const Real t0 = 0.1 * stop_time, t1 = 0.6 * stop_time;
    const Real a_translation = slope(run.time, run.speed, t0, t1);
    const Real a_spin = slope(run.time, run.spin_speed, t0, t1);
    std::printf("rolling: mu_r = %.3f, a = %.6f m/s^2 (v_x), %.6f (R w_y), rigid body %.6f; "
                "largest |F_t|/|F_n| %.4f\n",
                mu_r, a_translation, a_spin, expected, run.friction_ratio);
    // The rigid-body result ignores the contact's compliance: the lever arm shortens by half the
    // overlap (δ/R ≈ 2e-6 here) and the tangential spring holds a constant stretch once it
    // settles, while the step's error is O(Δt²) on a motion slower than the contact by 10⁴.
    // 0.1 % bounds these with room for the transient's tail in the fit.
    EXPECT_NEAR(a_translation / expected - 1, 0, 1e-3);
    EXPECT_NEAR(a_spin / expected - 1, 0, 1e-3); // still rolling without slip
    // The floor's friction that decelerates the centre, m |a| = (5/7) μ_r m g = 0.036 m g, is far
    // below the Coulomb limit 0.5 m g: the contact sticks, as the no-slip spin above confirms.
    EXPECT_LT(run.friction_ratio, 0.5);
}

TEST(DemRolling, WithoutRollingFrictionTheSphereRollsOn) {
    // μ_r = 0 with the same law: no torque, and a sphere rolling without slip keeps its speed
    // (the floor's friction then has nothing to resist). 1e-4 relative: the contact's start-up
    // transient only (the same bound of the first test's compliance, without a deceleration).
    const Real v0 = 0.05;
    const RollingRun run = rollOnTheFloor(0.0, v0, 0.05);
    ASSERT_FALSE(run.speed.empty());
    EXPECT_NEAR(run.speed.back() / v0 - 1, 0, 1e-4);
    EXPECT_NEAR(run.spin_speed.back() / v0 - 1, 0, 1e-4);
}

} // namespace
} // namespace tubebed
