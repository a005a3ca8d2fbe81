#pragma once
// The small value types every contact kernel works on: what one contact looks like at this
// instant (PairKinematics), the constants of the pair (PairMaterial) and what the kernel
// returns (ContactForce). SI units throughout; no I/O, no MPI.

#include "core/types.hpp"

#include <Eigen/Geometry> // cross products

namespace tubebed::dem {

// One contact of particle i with partner j (a particle or a wall) at this instant.
struct PairKinematics {
    Real overlap = 0;                      // δ_n = r_i + r_j − |x_i − x_j| > 0, m
    Vec3 normal = Vec3::UnitZ();           // unit, from j towards i
    Vec3 relative_velocity = Vec3::Zero(); // of i's surface relative to j's at the contact, m/s
    Real effective_radius = 0;             // R* = R_i R_j/(R_i + R_j); R_i for a wall, m
    Real effective_mass = 0;               // m* = m_i m_j/(m_i + m_j); m_i for a wall, kg
    Vec3 relative_spin = Vec3::Zero();     // ω_i − ω_j, rad/s (rolling resistance only)
};

// Constants of a pair of materials (docs/models.md 3.1).
struct PairMaterial {
    Real effective_youngs = 0; // Y*: 1/Y* = (1−ν_i²)/Y_i + (1−ν_j²)/Y_j, Pa
    Real effective_shear = 0;  // G*: 1/G* = 2(2−ν_i)(1+ν_i)/Y_i + 2(2−ν_j)(1+ν_j)/Y_j, Pa
    Real beta = 0;             // ln e/√(ln²e + π²) ≤ 0 (0 for e = 1)
    Real friction = 0;         // Coulomb coefficient μ
    Real rolling_friction = 0; // μ_r (rolling resistance models only)
};

// What a law needs of one pair at every step, computed once per pair (at each neighbour
// rebuild) from PairMaterial, R* and m* by the law's constants(): the per-step kernel then does
// no material algebra. The meaning of each entry is the law's (see its header).
struct PairConstants {
    Real stiffness_n = 0;
    Real stiffness_t = 0;
    Real damping_n = 0;
    Real damping_t = 0;
    Real friction = 0;
    Real rolling_friction = 0;
};

// Force on particle i (the partner gets the opposite); the torques follow from the lever arms.
struct ContactForce {
    Vec3 normal = Vec3::Zero();
    Vec3 tangential = Vec3::Zero();
    Vec3 rolling_torque = Vec3::Zero(); // on i (rolling resistance models only)
    bool sliding = false;
};

// β of docs/models.md 3.1 from a restitution coefficient e in (0, 1].
Real restitutionBeta(Real restitution);

// Builds the constants of a pair from the two materials' Y, ν and the mixed e, μ, μ_r.
PairMaterial combineMaterials(Real youngs_i, Real poisson_i, Real youngs_j, Real poisson_j,
                              Real restitution, Real friction, Real rolling_friction);

} // namespace tubebed::dem
