#pragma once
// Two-way momentum exchange: the particle forces of one coupling step as the fluid solver's
// per-cell inputs (fluid::FluidSolver: K, u_p, f), deposited with the void fraction's weights
// (and its filter, for `diffusion`), and the balance check. Per local cell c (V_c its volume,
// W the weights of VoidFraction):
//   K_c   = Σ_i β_i W_ic / V_c                    drag coefficient, kg/(m³ s), implicit in u;
//   u_p,c = Σ_i β_i W_ic v_i / Σ_i β_i W_ic       so that K_c u_p,c V_c = Σ_i β_i W_ic v_i;
//   f_c   = −Σ_i W_ic (F_vm,i) / V_c              explicit reaction of the virtual mass, N/m³,
// so the fluid feels K (u_p − u) + f = −(per-volume sum of the exchanged particle forces).
// Where the filtered Σ β W is not positive (round-off far from any particle) K = 0 there and its
// β v share moves into f; the number of such cells is reported.
//
// Order in one coupling step (after the DEM sub-steps, migration and ghost refresh):
//   1. VoidFraction::compute(store, ε)           ε into the fluid; log the report, act on
//                                                 below_floor (centroid) and the defect;
//   2. sampleUnfiltered(ε), sample(u) — u filtered, so that the drag balances — and sample or
//      sampleInterleaved(…, filtered) for ∇p, ∇·τ, Du_f/Dt        → FluidAtParticle per particle;
//   3. fluidForces(settings, fluid, particles, forces);
//   4. depositMomentumExchange(…) → K, u_p, f into the fluid solver's inputs (owned entries);
//   5. momentumBalance(…, u) with the u of step 2: log it (round-off);
//   6. the fluid step (PISO, with ε and ∂ε/∂t);
//   7. hold forces[i].held() on particle i for the next n DEM sub-steps, with the added mass
//      forces[i].added_mass in its integrator, and record its mean dv/dt for the next step's
//      ParticleState::acceleration.

#include "core/types.hpp"
#include "coupling/forces.hpp"
#include "coupling/void_fraction.hpp"
#include "parallel/communicator.hpp"

#include <span>
#include <string>
#include <vector>

namespace tubebed::coupling {

struct MomentumSources {
    std::vector<Real> drag_coefficient;  // K per local cell, kg/(m³ s)
    std::vector<Vec3> particle_velocity; // u_p per local cell, m/s
    std::vector<Vec3> explicit_force;    // f per local cell, N/m³
    std::int64_t cells_without_drag = 0; // cells with Σ β W ≤ 0 but a nonzero β v share
};

// forces/particles: one entry per owned particle of the last VoidFraction::compute(). Collective.
void depositMomentumExchange(const VoidFraction& void_fraction, const CouplingCells& cells,
                             std::span<const ParticleFluidForce> forces,
                             std::span<const ParticleState> particles, MomentumSources& sources);

struct MomentumBalance {
    Vec3 on_particles = Vec3::Zero(); // Σ over all particles of the exchanged forces, N
    Vec3 on_fluid = Vec3::Zero();     // Σ over all cells of V (K (u_p − u) + f), N
    Real relative_imbalance = 0;      // |on_particles + on_fluid| / |on_particles|

    std::string format() const;
};

// fluid_velocity: per local cell (owned entries read) — the field whose samples gave the drag.
// Collective.
MomentumBalance momentumBalance(const parallel::Communicator& comm, const CouplingCells& cells,
                                std::span<const ParticleFluidForce> forces,
                                std::span<const ParticleState> particles,
                                const MomentumSources& sources,
                                std::span<const Vec3> fluid_velocity);

} // namespace tubebed::coupling
