#pragma once
// The coupled CFD-DEM time loop (docs/models.md 5) and the
// fluid-only loop. One coupling step of Δt_f:
//   1. n = Δt_f/Δt_p DEM sub-steps with the fluid forces of the previous step held
//      (store.external_force; the added mass C_vm ρ_f V_p implicit in the DEM's integrator),
//      migration and ghosts as in the DEM-only loop;
//   2. void fraction ε from the owned particles (halo refreshed), into the fluid (two-way);
//   3. fluid state averaged over each particle's support (ε, u, ∇p_rgh, ∇·τ, Du_f/Dt) and the
//      fluid forces (coupling::fluidForces);
//   4. the drag and virtual-mass reactions deposited as the fluid's K, u_p and f (two-way), the
//      momentum balance of the exchange checked;
//   5. the PISO step with ε and ∂ε/∂t; monitors and the progress line.
// The fluid works with the modified pressure p_rgh, so the particles get the buoyancy
// −ρ_f V_p g explicitly (coupling::PressureKind::modified_pressure).
// One-way coupling (coupling.two_way: false): the fluid is told neither the particles' volume
// nor their forces; the particles see the fluid as it is (ε = 1 there).
// The loop uses its own halo plan, deep enough for the void fraction's support; the fluid's
// local mesh and the coupling cells share it, so their local cell numbers agree.

#include "app/domain.hpp"
#include "config/case.hpp"
#include "coupling/exchange.hpp"
#include "coupling/forces.hpp"
#include "coupling/void_fraction.hpp"
#include "dem/dem_system.hpp"
#include "fields/local_mesh.hpp"
#include "fluid/fluid_solver.hpp"
#include "io/checkpoint.hpp"
#include "parallel/communicator.hpp"
#include "parallel/ghosts.hpp"
#include "parallel/halo.hpp"
#include "particles/store.hpp"

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

namespace tubebed::app {

// Per owned cell the fluid's material acceleration ∂u/∂t + (u·∇)u (m/s², Gauss gradients with
// zero-gradient boundaries) and μ∇²u (N/m³, the viscous stress divergence of an incompressible
// fluid, with the faces' non-orthogonal part; walls no-slip unless slip_wall), which the
// virtual-mass and viscous forces sample; either may be skipped. mask: the cells wanted
// (numLocal entries), or all. Collective when with_stress (a halo exchange).
void fluidDerivatives(const fields::LocalMesh& mesh, const fields::VectorField& u,
                      const fields::VectorField& u_old, Real dt, Real viscosity, bool slip_wall,
                      bool with_material, bool with_stress, const std::vector<char>* mask,
                      fields::VectorField& material, fields::VectorField& stress_divergence);

// ∂ε/∂t per owned cell in the `flux` form of coupling.void_fraction_rate: ∇·J, J the solid
// superficial velocity (Σ_i V_i v_i of the owned particles deposited with the void fraction's
// weights over the cell volume, unfiltered), with linear face interpolation and no flux through
// the boundary, then filtered as ε is. After void_fraction.compute() on the same store.
// Collective.
void voidFractionRateFromFlux(const fields::LocalMesh& mesh, coupling::VoidFraction& void_fraction,
                              const particles::ParticleStore& store, std::span<Real> rate);

// The fluid settings a case asks for.
fluid::FluidSettings fluidSettingsFor(const config::Case& simulation_case);
// DEM sub-steps per fluid step; throws InputError unless time.fluid_dt is a whole multiple of
// time.dem_dt.
int subStepsFor(const config::Case& simulation_case);
// Throws InputError naming the key when a coupled case's model names or steps do not fit
// together (what a coupled run checks before its first step).
void checkCouplingKeys(const config::Case& simulation_case);
// The particle-force settings a case asks for (model names checked: InputError).
coupling::ForceSettings forceSettingsFor(const config::Case& simulation_case);

struct CouplingStepReport {
    long step = 0;
    Real time = 0;           // s, at the end of the step
    Real inlet_velocity = 0; // superficial, m/s
    fluid::StepReport fluid;
    coupling::VoidFractionReport void_fraction; // two-way only (one-way: default)
    coupling::MomentumBalance balance;          // two-way only
    std::int64_t particles = 0;                 // global
    Vec3 mean_particle_velocity = Vec3::Zero(); // over all particles, m/s
    Real mean_particle_height = 0;              // m

    std::string format() const; // one log line
};

class CoupledLoop {
public:
    // Builds the DEM, the fluid and the coupling on the domain. The store may already hold
    // particles (placed by the caller); if no rank holds any, the case's insertion fills it on
    // rank 0 and migrates them. Collective. The case, domain and store must outlive the loop.
    // With `restart`, the particles, the fluid and the clock come from a checkpoint instead
    // (the store must be empty): the run continues where checkpointData() was taken.
    CoupledLoop(const config::Case& simulation_case, const Domain& domain,
                const parallel::Communicator& comm, particles::ParticleStore& store,
                const io::CheckpointData* restart = nullptr);
    ~CoupledLoop();
    CoupledLoop(const CoupledLoop&) = delete;
    CoupledLoop& operator=(const CoupledLoop&) = delete;

    // One coupling step (fluid step Δt_f with its DEM sub-steps). Collective.
    CouplingStepReport step();

    // Everything the next step reads of the past, whole on every rank (rank 0 writes it):
    // every particle column with its contact history and held fluid force, the fluid's
    // velocity, pressure, ε and face fluxes, the velocity of the step before (Du_f/Dt), the
    // inflow and the clock. Collective.
    io::CheckpointData checkpointData() const;
    // After a checkpoint: rebuilds what a restart from it rebuilds (ghosts, neighbour lists, the
    // pressure preconditioner), so that the run and its restart go on alike. Collective.
    void rebuildAsRestarted();

    Real time() const { return fluid_->time(); }
    const parallel::Communicator& comm() const { return comm_; }
    // The superficial inflow from the next step on (settling stage, ramp), m/s.
    void setInletVelocity(Real superficial_velocity);
    Real inletVelocity() const { return inlet_velocity_; }
    // Ends a stage: the clock (time and step count) starts again from zero.
    void restartClock();
    // Frozen particles (a fixed bed) do not move: the DEM sub-steps are skipped and their
    // velocities are zero; the fluid still sees their volume and drag.
    void freezeParticles(bool frozen);
    Real fluidTimeStep() const { return fluid_dt_; }
    int subSteps() const { return sub_steps_; }
    const fluid::FluidSolver& fluid() const { return *fluid_; }
    const dem::DemSystem& dem() const { return *dem_; }
    const fields::LocalMesh& localMesh() const { return *local_; }
    // The last fluid forces per owned particle, in the store's order at the time they were
    // computed (valid until the next migration).
    const std::vector<coupling::ParticleFluidForce>& forces() const { return forces_; }
    // The fluid a particle of this rank felt over the step (sampled at the step's start) and
    // the forces it gave: one line for a fault's diagnosis, empty when the particle is not here.
    std::string describeFluidAt(GlobalId id) const;
    // Advice when the drag is held explicitly and the fluid pushed a named particle of this
    // rank with more than ten times its weight; empty otherwise.
    std::string explicitDragAdvice(const std::vector<GlobalId>& ids) const;

private:
    void demSubSteps();
    // Steps 2–4: ε, the particle forces (held from now on) and the fluid's sources.
    void couple(CouplingStepReport& report);
    // Throws Fault (on every rank) when an explicit drag or added mass would be unstable.
    void checkExplicitStability() const;
    // Warns (once) where the fluid's share of the virtual mass can make the fluid oscillate.
    void checkVirtualMassFeedback(const coupling::VoidFractionReport& report);
    // Every particle to the rank that owns the cell holding its centre in `partition` (the
    // fluid's unless given).
    // rows: one row per owned particle, moved along with them.
    void migrateToOwners(const parallel::Partition* partition = nullptr,
                         coupling::ParticlePieces* rows = nullptr);
    // parallel.dem_partition = particles: slabs cut by the particles' count per layer, renewed
    // with their regions when the cuts move. Collective.
    void updateDemPartition();
    void restoreParticles(const io::CheckpointData& data);
    void restoreFluid(const io::CheckpointData& data);
    void sampleFluid(std::vector<coupling::FluidAtParticle>& fluid_at_particles);
    // The index of a particle of this rank in forces_ and sampled_, if it was there.
    std::optional<std::size_t> sampledIndex(GlobalId id) const;

    const config::Case& case_;
    const Domain& domain_;
    parallel::Communicator comm_;
    particles::ParticleStore& store_;

    dem::DemSettings dem_settings_;
    std::unique_ptr<dem::DemSystem> dem_;
    std::unique_ptr<parallel::GhostRegions> regions_;
    std::unique_ptr<parallel::GhostPlan> ghosts_;
    bool separate_dem_ = false; // the DEM sub-steps on slabs of their own (dem_partition_)
    parallel::Partition dem_partition_;
    std::unique_ptr<parallel::GhostRegions> dem_regions_;

    parallel::HaloPlan plan_;
    std::unique_ptr<fields::LocalMesh> local_;
    std::unique_ptr<coupling::CouplingCells> cells_;
    std::unique_ptr<coupling::VoidFraction> void_fraction_;
    std::unique_ptr<fluid::FluidSolver> fluid_;

    coupling::ForceSettings force_settings_;
    bool two_way_ = true;
    bool flux_rate_ = true; // ∂ε/∂t as the divergence of the solid flux (else ε differences)
    bool semi_implicit_drag_ = false; // −β v_p implicit in every DEM sub-step
    bool implicit_added_mass_ = true; // false: the paper form, added mass explicit (lagged)
    Real fluid_dt_ = 0;
    Real inlet_velocity_ = 0;
    bool frozen_ = false;
    int sub_steps_ = 1;

    std::vector<Real> eps_;
    std::vector<coupling::ParticleFluidForce> forces_;
    std::vector<coupling::ParticleState> states_;
    std::vector<coupling::FluidAtParticle> sampled_; // per owned particle, as forces_
    std::vector<GlobalId> sampled_ids_;              // the particles of forces_, in order
    // The void fraction's pieces of the owned particles, located on the DEM's slabs at the end of
    // the sub-steps; couple() uses them once (empty: it locates the particles itself).
    std::optional<coupling::ParticlePieces> located_;
    coupling::MomentumSources sources_;
    coupling::VoidFractionReport last_void_fraction_;
    bool virtual_mass_feedback_warned_ = false;
    coupling::MomentumBalance last_balance_;
    std::unordered_map<GlobalId, Vec3> acceleration_; // mean dv/dt over the last fluid step
    fields::VectorField previous_velocity_;           // fluid u at the start of the last step
    std::vector<char> sample_mask_;  // the cells the filtered sample reads, per local cell
    std::vector<Real> sample_input_; // the sampled fields interleaved per local cell
};

// The inflow at time t of the flow stage: fluid.inlet_velocity, ramped linearly from 0 over
// coupling.inlet_ramp_time when that is set.
Real inletVelocityAt(const config::Case& simulation_case, Real time);

// The coupled run of a case (physics.fluid and physics.particles). An optional settling stage
// in still water (time.settle > 0: the paper's protocol) runs until the bed is at rest, its
// monitors in run_dir/settling.csv; then the clock starts at t = 0 with the inflow on and the
// loop runs until time.end, writing particles.h5 (the settled bed is its first snapshot),
// fields.h5, monitor.csv, every step's coupling figures in coupling.csv and a progress line with
// an ETA per monitor interval.
// restart_dir non-empty: continue the run in that folder from its checkpoint.h5 (the output
// files keep what they held up to the checkpoint). A settling stage ends by writing settled.h5
// (a checkpoint of the settled bed at t = 0); from_dir non-empty: start from that file of
// another run instead of settling (one settled bed for several flow rates). A checkpoint is written
// every output.checkpoint_interval, in the settling stage too (a restart then settles on), and
// when SIGTERM or SIGUSR1 arrives (the run then stops cleanly after the step in progress: batch
// systems send these before the time limit; in the settling stage at its next monitor row).
// Returns false when it stopped so, true when it reached time.end.
bool runCoupled(const config::Case& simulation_case, const Domain& domain,
                const parallel::Communicator& comm, particles::ParticleStore& store,
                const std::string& run_dir, const std::string& restart_dir = "",
                const std::string& from_dir = "");

// A fluid-only run (physics.particles: false): the PISO loop with ε = 1, monitors as above,
// checkpoints every output.checkpoint_interval and on SIGTERM/SIGUSR1 (then it returns false);
// restart_dir non-empty: continues that run from its checkpoint.h5.
bool runFluid(const config::Case& simulation_case, const Domain& domain,
              const parallel::Communicator& comm, const std::string& run_dir,
              const std::string& restart_dir = "");

} // namespace tubebed::app
