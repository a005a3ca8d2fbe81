#pragma once
// The velocity-Verlet updates of the owned particles as flat loops over their columns, built in
// one clone per vector width like the contact kernels: the per-particle loop with a floating
// checksum could not vectorize, and took about a tenth of a small bed's step.

#include "core/types.hpp"

#include <cstddef>

namespace tubebed::dem {

// The columns of a half kick: velocities, spins (updated), forces, external forces, torques
// (3 a particle), and per particle the drag coefficient β and the inverse mass and inertia.
struct KickColumns {
    Real* velocity = nullptr;
    Real* omega = nullptr;
    const Real* force = nullptr;
    const Real* external_force = nullptr;
    const Real* torque = nullptr;
    const Real* drag = nullptr;
    const Real* inverse_mass = nullptr;
    const Real* inverse_inertia = nullptr;
};

// v ← (v + ½Δt (F + F_ext)/m) / (1 + ½Δt β/m) and ω ← ω + ½Δt T/I for n particles; returns
// whether every new velocity and spin is finite.
bool halfKick(const KickColumns& c, std::size_t n, Real half_dt);
// The same without the check (the first half kick, whose inputs the last check saw).
void halfKickUnchecked(const KickColumns& c, std::size_t n, Real half_dt);
// x ← x + Δt v over `count` coordinates.
void drift(Real* position, const Real* velocity, std::size_t count, Real dt);
// The body forces of n particles: force ← W − β v and torque ← 0, with W (3 a particle) the
// particle's weight m g_eff and β (1 a particle) its stand-in drag.
void bodyForces(Real* force, Real* torque, const Real* weight, const Real* drag,
                const Real* velocity, std::size_t n);
// The largest |a[k] − b[k]| over `count` coordinates (+∞ if one is not finite), 0 if count is 0.
Real largestDifference(const Real* a, const Real* b, std::size_t count);

} // namespace tubebed::dem
