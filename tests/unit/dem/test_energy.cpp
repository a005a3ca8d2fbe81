// Energy conservation of the integrator with e = 1 and no friction (validation 3):
//  - one head-on collision at Δt, Δt/2 and Δt/4 (the contact entering at the same phase of a
//    step): the energy error converges at second order;
//  - a frictionless elastic gas of 100 beads of both species in a closed stretch of tube,
//    run for 10^4 collisions (particle–particle and particle–wall): the total energy (kinetic
//    plus the normal springs) drifts by no more than the sum of the per-collision errors,
//    each bounded by the worst relative error of a single collision at the same step;
//  - the same gas at Δt and Δt/2 over six seeds: the drift shrinks as second order does, so it
//    is the integrator's and not a bias of how contacts start or end.

#include "collision.hpp"
#include "dem/dem_system.hpp"
#include "dem/timestep.hpp"
#include "particles/insertion.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <limits>

namespace tubebed {
namespace {

dem::DemSettings elasticSettings(Real youngs_scale) {
    dem::DemSettings s = testing::paperSettings(1.0, 0.0);
    for (auto& sp : s.species)
        sp.material.youngs_modulus *= youngs_scale;
    s.max_impact_speed = 2.0;
    s.time_step = s.time_step_fraction * dem::timeStepReport(s).min_hertz_time;
    return s;
}

Real relativeCollisionError(const dem::DemSettings& s, int a, int b, Real speed, Real dt,
                            Real phase) {
    testing::CollisionSpec spec{a, b, speed, 0, dt, 2 + phase};
    const auto r = testing::collide(s, spec);
    return std::abs(r.kinetic_after - r.kinetic_before) / r.kinetic_before;
}

// The error left by one collision oscillates with where in a step the contact starts and
// ends, so each step's error is the largest over 16 entry phases (the envelope).
Real worstCollisionError(const dem::DemSettings& s, int a, int b, Real speed, Real dt) {
    Real worst = 0;
    for (int k = 0; k < 16; ++k)
        worst = std::max(worst, relativeCollisionError(s, a, b, speed, dt, (k + 0.5) / 16));
    return worst;
}

TEST(DemEnergy, OneCollisionConvergesAtSecondOrder) {
    const auto s = elasticSettings(1.0);
    for (int b : {1, 0}) {
        Real errors[3];
        for (int k = 0; k < 3; ++k)
            errors[k] = worstCollisionError(s, 1, b, 1.0, s.time_step / (1 << k));
        const Real order1 = std::log2(errors[0] / errors[1]);
        const Real order2 = std::log2(errors[1] / errors[2]);
        const Real order = 0.5 * std::log2(errors[0] / errors[2]); // least-squares slope
        std::printf("alumina-%s: largest relative energy error %.3e, %.3e, %.3e at dt, dt/2, "
                    "dt/4 (dt = %.3g s); order over the three %.2f (halvings %.2f, %.2f)\n",
                    b ? "alumina" : "wall", errors[0], errors[1], errors[2], s.time_step, order,
                    order1, order2);
        // Second order: the slope over the three steps; the single halvings scatter around it
        // because the error oscillates with where the contact ends in a step. 1.8 leaves room
        // for that scatter without admitting first order.
        EXPECT_GT(order, 1.8);
    }
}

TEST(DemEnergy, AnElasticGasShowsNoSecularDrift) {
    // E scaled down 300× (still ≫ 5e6 Pa): the contacts stay Hertzian (δ/r < 5 % at 2 m/s)
    // and the run affordable.
    const auto s = elasticSettings(1.0 / 300);
    const dem::TubeWalls walls{0.0127, 0.0, 0.08};
    particles::ParticleStore store;
    std::vector<particles::InsertionBatch> batches = {{1, 50, s.species[0].radius(), 0.0, 0.08},
                                                      {2, 50, s.species[1].radius(), 0.0, 0.08}};
    dem::DemSystem::addParticles(store, s, particles::insertRandom(batches, walls.radius, 7), 0);
    particles::Xoshiro256 rng(11);
    Real largest_speed = 0;
    for (std::size_t i = 0; i < store.numOwned(); ++i) {
        store.velocity[i] = Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
        largest_speed = std::max(largest_speed, store.velocity[i].norm());
    }
    dem::DemSystem dem(s, walls, store);
    dem.initialize();
    const Real energy0 = dem.kineticEnergy() + dem.contactEnergy();
    const int target = 10000;
    long steps = 0;
    Real worst_excursion = 0;
    while (dem.statistics().contacts_started + dem.statistics().wall_contacts_started < target) {
        dem.step();
        ++steps;
        if (steps % 2000 == 0)
            worst_excursion = std::max(
                worst_excursion, std::abs(dem.kineticEnergy() + dem.contactEnergy() - energy0));
        ASSERT_LT(steps, 5000000) << "too few collisions";
    }
    const Real drift = dem.kineticEnergy() + dem.contactEnergy() - energy0;
    // Per-collision bound: the worst single-collision error (alumina pair, the stiffest and
    // lightest-damped case, at 2× the largest initial speed, the envelope over entry phases).
    Real worst_relative = 0;
    for (Real phase : {0.1, 0.35, 0.6, 0.85})
        worst_relative = std::max(
            worst_relative, relativeCollisionError(s, 1, 1, 2 * largest_speed, s.time_step, phase));
    const Real bound = worst_relative * dem.statistics().impact_energy;
    std::printf("gas: %ld steps of %.3g s, %lld pair + %lld wall collisions, energy %.6e J, "
                "drift %+.3e J (largest excursion %.3e J), sum of per-collision bounds %.3e J "
                "(worst relative error %.2e x impact energy %.3e J)\n",
                steps, s.time_step, static_cast<long long>(dem.statistics().contacts_started),
                static_cast<long long>(dem.statistics().wall_contacts_started), energy0, drift,
                worst_excursion, bound, worst_relative, dem.statistics().impact_energy);
    EXPECT_LE(std::abs(drift), bound);
    EXPECT_LE(worst_excursion, bound);
}

// The gas of AnElasticGasShowsNoSecularDrift (insertion seed `seed`, velocities from seed + 4)
// run to `collisions` collisions at step dt: the energy drift relative to the impact energy.
Real gasRelativeDrift(dem::DemSettings s, std::uint64_t seed, Real dt, int collisions) {
    s.time_step = dt;
    const dem::TubeWalls walls{0.0127, 0.0, 0.08};
    particles::ParticleStore store;
    std::vector<particles::InsertionBatch> batches = {{1, 50, s.species[0].radius(), 0.0, 0.08},
                                                      {2, 50, s.species[1].radius(), 0.0, 0.08}};
    dem::DemSystem::addParticles(store, s, particles::insertRandom(batches, walls.radius, seed), 0);
    particles::Xoshiro256 rng(seed + 4);
    for (std::size_t i = 0; i < store.numOwned(); ++i)
        store.velocity[i] = Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    dem::DemSystem dem(s, walls, store);
    dem.initialize();
    const Real energy0 = dem.kineticEnergy() + dem.contactEnergy();
    long steps = 0;
    while (dem.statistics().contacts_started + dem.statistics().wall_contacts_started <
           collisions) {
        dem.step();
        if (++steps > 10000000)
            return std::numeric_limits<Real>::quiet_NaN();
    }
    return (dem.kineticEnergy() + dem.contactEnergy() - energy0) / dem.statistics().impact_energy;
}

TEST(DemEnergy, AnElasticGasDriftsAQuarterAsMuchAtHalfTheStep) {
    // What drift the gas has is the integrator's: halving the step must shrink it as the single
    // collision's error shrinks, by 4 (second order), where a drift that does not come from the
    // step (a bias in how contacts start or end) would stay. Each seed's drift is a sum of
    // errors of both signs, so one seed's ratio scatters; the root mean square over six seeds
    // at Δt and at Δt/2 is compared. Bound 0.4: below what a first-order or a step-independent
    // drift gives (0.5 and 1, around which six seeds scatter), above the 0.09–0.29 that six
    // sets of six seeds gave (this set: 0.25, the second-order 0.25).
    const auto s = elasticSettings(1.0 / 300);
    const int collisions = 4000;
    Real sum_full = 0, sum_half = 0;
    for (std::uint64_t seed = 21; seed < 27; ++seed) {
        const Real full = gasRelativeDrift(s, seed, s.time_step, collisions);
        const Real half = gasRelativeDrift(s, seed, 0.5 * s.time_step, collisions);
        ASSERT_TRUE(std::isfinite(full) && std::isfinite(half)) << "too few collisions";
        std::printf("seed %llu: drift / impact energy %+.3e at dt, %+.3e at dt/2\n",
                    static_cast<unsigned long long>(seed), full, half);
        sum_full += full * full;
        sum_half += half * half;
    }
    const Real ratio = std::sqrt(sum_half / sum_full);
    std::printf("rms drift at dt/2 over rms drift at dt: %.3f (second order: 0.25)\n", ratio);
    EXPECT_LT(ratio, 0.4);
}

} // namespace
} // namespace tubebed
