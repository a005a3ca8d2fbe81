#pragma once
// Single collisions driven through DemSystem on one rank: two particles head-on (or a particle
// on the bottom wall), measured from the positions and forces at every step.

#include "dem/dem_system.hpp"
#include "dem_test_setup.hpp"

#include <cmath>
#include <stdexcept>

namespace tubebed::testing {

struct CollisionSpec {
    int species_a = 1;
    int species_b = 1; // 0: the bottom wall
    Real speed = 1;    // relative normal speed at impact, m/s
    Real angle = 0;    // incidence from the wall normal, rad (wall only)
    Real time_step = 0;
    Real approach_steps = 2.37; // initial gap = speed · time_step · approach_steps
};

struct CollisionResult {
    Real restitution = 0; // −v_n,after/v_n,before
    Real duration = 0;    // zero crossings of the overlap, interpolated
    Real peak_force = 0;  // normal force, parabola through the largest samples
    Real kinetic_before = 0;
    Real kinetic_after = 0;
    Vec3 velocity_after = Vec3::Zero(); // particle a
    Vec3 omega_after = Vec3::Zero();
    int contact_steps = 0;
};

inline CollisionResult collide(const dem::DemSettings& base, const CollisionSpec& spec) {
    dem::DemSettings settings = base;
    settings.time_step = spec.time_step;
    settings.accept_long_time_step = true; // the spec chooses the step on purpose
    const dem::TubeWalls walls{0.0127, 0.0, 0.45};
    particles::ParticleStore store;
    const Real ra = settings.species[static_cast<std::size_t>(spec.species_a - 1)].radius();
    const Real gap = spec.speed * spec.time_step * spec.approach_steps;
    const bool wall = spec.species_b == 0;
    Vec3 normal; // from b (or the wall) to a
    if (wall) {
        normal = Vec3::UnitZ();
        const Vec3 v(spec.speed * std::tan(spec.angle), 0, -spec.speed);
        store.addOwned(particleOf(settings, spec.species_a, 0, Vec3(0, 0, ra + gap), v));
    } else {
        normal = -Vec3::UnitZ();
        const Real rb = settings.species[static_cast<std::size_t>(spec.species_b - 1)].radius();
        const Real z = 0.2;
        store.addOwned(
            particleOf(settings, spec.species_a, 0, Vec3(0, 0, z), Vec3(0, 0, 0.5 * spec.speed)));
        store.addOwned(particleOf(settings, spec.species_b, 1, Vec3(0, 0, z + ra + rb + gap),
                                  Vec3(0, 0, -0.5 * spec.speed)));
    }
    dem::DemSystem dem(settings, walls, store);
    dem.initialize();
    auto index = [&](GlobalId id) {
        for (std::size_t i = 0; i < store.numOwned(); ++i)
            if (store.id[i] == id)
                return i;
        throw std::logic_error("particle lost");
    };
    auto overlap = [&]() {
        const std::size_t a = index(0);
        if (wall)
            return ra - store.position[a].z();
        const std::size_t b = index(1);
        return store.radius[a] + store.radius[b] - (store.position[a] - store.position[b]).norm();
    };
    auto relativeNormalVelocity = [&]() {
        const std::size_t a = index(0);
        const Vec3 rel = wall ? store.velocity[a] : store.velocity[a] - store.velocity[index(1)];
        return rel.dot(normal);
    };
    CollisionResult out;
    out.kinetic_before = dem.kineticEnergy();
    const Real v_before = relativeNormalVelocity();
    const Real dt = spec.time_step;
    Real previous_overlap = overlap();
    Real t = 0, t_in = -1, t_out = -1;
    Real f_prev2 = 0, f_prev = 0, peak = 0, peak_fit = 0;
    const int limit = 100000;
    for (int n = 0; n < limit; ++n) {
        dem.step();
        t += dt;
        const Real delta = overlap();
        const Real f = store.force[index(0)].dot(normal);
        if (previous_overlap <= 0 && delta > 0)
            t_in = t - dt + dt * (-previous_overlap) / (delta - previous_overlap);
        if (delta > 0)
            ++out.contact_steps;
        // Parabola through three samples around a local maximum of the force.
        if (f_prev > peak && f_prev >= f && f_prev >= f_prev2) {
            peak = f_prev;
            const Real curvature = f - 2 * f_prev + f_prev2;
            peak_fit =
                curvature < 0 ? f_prev - (f - f_prev2) * (f - f_prev2) / (8 * curvature) : f_prev;
        }
        f_prev2 = f_prev;
        f_prev = f;
        if (previous_overlap > 0 && delta <= 0) {
            t_out = t - dt + dt * previous_overlap / (previous_overlap - delta);
            break;
        }
        previous_overlap = delta;
    }
    if (t_in < 0 || t_out < 0)
        throw std::logic_error("the collision did not complete");
    dem.step(); // free flight: the velocities no longer change
    out.restitution = -relativeNormalVelocity() / v_before;
    out.duration = t_out - t_in;
    out.peak_force = peak_fit;
    out.kinetic_after = dem.kineticEnergy();
    out.velocity_after = store.velocity[index(0)];
    out.omega_after = store.omega[index(0)];
    return out;
}

// Hertz theory for an elastic impact at relative speed v (Johnson, Contact Mechanics, 11.2).
struct HertzImpact {
    Real max_overlap = 0;
    Real peak_force = 0;
    Real duration = 0;
};

inline HertzImpact hertzImpact(Real effective_mass, Real effective_radius, Real effective_youngs,
                               Real v) {
    HertzImpact h;
    h.max_overlap = std::pow(
        15 * effective_mass * v * v / (16 * effective_youngs * std::sqrt(effective_radius)), 0.4);
    h.peak_force =
        (4.0 / 3.0) * effective_youngs * std::sqrt(effective_radius) * std::pow(h.max_overlap, 1.5);
    // t_c = 2 δ_max/v ∫0^1 (1 − x^{5/2})^{−1/2} dx, the integral = (2/5) B(2/5, 1/2).
    const Real integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
    h.duration = 2 * h.max_overlap / v * integral;
    return h;
}

// The restitution coefficient that the damping law gives exactly: the dimensionless normal
// motion x'' = −x^{3/2} − α x^{1/4} x', x(0) = 0, x'(0) = 1, α = √5 |β| (docs/models.md 3.2),
// integrated by RK4 with a step 1e-6 of the contact time until x returns to 0.
inline Real exactLawRestitution(Real beta) {
    const Real alpha = std::sqrt(5.0) * std::abs(beta);
    auto accel = [alpha](Real x, Real v) {
        const Real xp = std::max(x, 0.0);
        return -std::pow(xp, 1.5) - alpha * std::pow(xp, 0.25) * v;
    };
    Real x = 0, v = 1;
    const Real h = 3e-6;
    for (int n = 0; n < 10000000; ++n) {
        const Real k1x = v, k1v = accel(x, v);
        const Real k2x = v + 0.5 * h * k1v, k2v = accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        const Real k3x = v + 0.5 * h * k2v, k3v = accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        const Real k4x = v + h * k3v, k4v = accel(x + h * k3x, v + h * k3v);
        const Real x_new = x + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        const Real v_new = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
        if (n > 10 && x_new <= 0) {
            // Velocity at the crossing by linear interpolation in x.
            const Real s = x / (x - x_new);
            return -(v + s * (v_new - v));
        }
        x = x_new;
        v = v_new;
    }
    throw std::logic_error("the reference collision did not end");
}

} // namespace tubebed::testing
