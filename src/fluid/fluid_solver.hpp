#pragma once
// Incompressible volume-averaged Navier–Stokes ("model A", the pressure shared by the phases),
// collocated finite volume, implicit Euler, PISO:
//   ∂(εu)/∂t + ∇·(εuu) = −ε∇p/ρ + ∇·(εν(∇u + ∇uᵀ)) + εg + (K(u_p − u) + f)/ρ,
//   ∂ε/∂t + ∇·(εu) = 0,
// u the interstitial velocity, ε a given cell field (1 by default), K ≥ 0 a drag coefficient
// per cell (kg/(m³ s), implicit in the momentum matrix), u_p the particle velocity and f an
// explicit force density (N/m³).
//
// Gravity. With model A, −ε∇p + ερg = −ε∇p_rgh with p_rgh = p − ρ g·(x − x_out), x_out the
// centroid of the outlet: the solver works with p_rgh (kinematic, p_rgh/ρ, internally), which
// the outlet fixes to 0, so p = 0 on the (horizontal) outlet plane too and the hydrostatic
// part never enters the discrete equations. modifiedPressure() is p_rgh, staticPressure() is
// p = p_rgh + ρ g·(x − x_out); both in Pa. The field to write as "p" is staticPressure().
//
// Discretisation. Fluxes F_f = ε_f u_f·S_f (superficial volume flux, m³/s) live on faces;
// momentum uses the non-conservative bounded form ε⁰(u − u⁰)V/Δt + Σ_f F_f (u_f − u_P), the
// conservative form minus u_P times continuity. Convection: upwind implicit plus a deferred
// higher-order correction (limited linear by default). Diffusion: the orthogonal part
// implicit, the non-orthogonal part and the transpose term explicit. Pressure: Rhie–Chow face
// fluxes F = (ε HbyA)_f·S − (εD)_f (∇p)_f·S with D = εV/a_P and the compact face gradient
// (no checkerboarding), its Laplacian coefficient (εD)_f (the ε² of model A). The superficial
// products are interpolated, not ε_f times interpolated interstitial values: a uniform
// superficial flux through a jump of ε then gives no spurious pressure step there. The
// explicit part of the face gradient (the non-orthogonal remainder, and the difference between
// the εD-weighted and the plain mean of the cell gradients, which vanishes where εD is smooth)
// comes from the latest pressure; the same face gradient corrects the fluxes, so they satisfy
// the discrete continuity to the solver tolerance. Boundary conditions: the inlet fixes the
// superficial velocity (ε u = Ū, uniform or parabolic), the outlet p_rgh = 0 with
// zero-gradient velocity, the wall no-slip or slip.

#include "core/types.hpp"
#include "fields/cell_field.hpp"
#include "fields/local_mesh.hpp"
#include "fluid/extruded_preconditioner.hpp"
#include "fluid/settings.hpp"
#include "linsolve/sparse_solver.hpp"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace tubebed::fluid {

struct StepReport {
    long step = 0;
    Real time = 0.0; // at the end of the step, s
    // One entry per pressure solve, in order (correctors × non-orthogonal iterations).
    std::vector<linsolve::SolveReport> pressure;
    std::array<int, 3> momentum_iterations{0, 0, 0};
    std::array<Real, 3> momentum_initial_residual{0, 0, 0}; // normalised
    std::array<Real, 3> momentum_final_residual{0, 0, 0};
    Real max_courant = 0.0;
    Real through_flow = 0.0; // inlet superficial volume flux, m³/s
    // Σ over all cells of the discrete V ∂ε/∂t + Σ_f F_f, over the through-flow (signed), and
    // the largest single-cell value over the through-flow.
    Real mass_imbalance = 0.0;
    Real max_cell_mass_imbalance = 0.0;
    Real inlet_pressure = 0.0; // area mean of the modified pressure on the inlet, Pa
    // Wall seconds per phase (this rank).
    double seconds_momentum = 0.0, seconds_pressure_assembly = 0.0, seconds_pressure_solve = 0.0,
           seconds_correction = 0.0, seconds_total = 0.0;

    int pressureIterations() const;
    std::string format() const; // one log line
};

class FluidSolver {
public:
    // Collective. The local mesh must outlive the solver.
    FluidSolver(const fields::LocalMesh& mesh, const FluidSettings& settings);
    ~FluidSolver();
    FluidSolver(const FluidSolver&) = delete;
    FluidSolver& operator=(const FluidSolver&) = delete;

    const FluidSettings& settings() const { return settings_; }
    const fields::LocalMesh& mesh() const { return mesh_; }

    // ---- inputs for the coming step (owned entries; the solver refreshes the halos)
    fields::ScalarField& voidFraction() { return eps_; }     // ε at the end of the step
    fields::ScalarField& dragCoefficient() { return drag_; } // K, kg/(m³ s)
    fields::VectorField& particleVelocity() { return particle_velocity_; }
    fields::VectorField& explicitForce() { return explicit_force_; } // N/m³
    // ∂ε/∂t per owned cell (1/s) for continuity, used instead of (ε − ε⁰)/Δt once
    // useVoidFractionRate(true) was called: the coupling gives it as the divergence of the solid
    // volume flux, smooth in time where the difference of deposited ε jumps as particle volume
    // crosses cell faces (those jumps over Δt drive pressure spikes ∝ 1/Δt²).
    fields::ScalarField& voidFractionRate() { return eps_rate_; }
    void useVoidFractionRate(bool use) { use_eps_rate_ = use; }
    // Sets ε for the start of the run too (no ∂ε/∂t in the first step).
    void setInitialVoidFraction(const fields::ScalarField& eps);
    // Sets u (owned entries) and the face fluxes interpolated from it.
    void setVelocity(const fields::VectorField& velocity);
    // The superficial inlet velocity from the next step on (an inflow ramp or switch), m/s.
    void setInletVelocity(Real superficial_velocity);
    // Restarts the clock (time and step count), e.g. at the end of a settling stage.
    void setClock(Real time, long step);

    // ---- checkpoint state: everything the next step reads of the past, in global numbering
    // (cells by global id, face fluxes by mesh face index), so that a run restarts on any
    // partition. exportState fills this rank's part (owned cells, the faces whose mesh owner
    // cell it owns; the other entries untouched, so zero-filled arrays summed over the ranks are
    // whole); importState takes the whole arrays (every rank reads all).
    struct State {
        std::vector<Vec3> velocity;  // per cell
        std::vector<Real> pressure;  // kinematic p_rgh per cell
        std::vector<Real> eps;       // per cell, the ε the last step ended with
        std::vector<Real> face_flux; // per mesh face (internal and boundary)
        Real time = 0;
        long step = 0;
        Real inlet_velocity = 0;
    };
    void exportState(State& state) const;
    void importState(const State& state);
    // A fresh pressure solver, as a restarted run starts with. Collective.
    void resetPressureSolver();

    // ---- state
    const fields::VectorField& velocity() const { return u_; } // interstitial, m/s
    fields::ScalarField modifiedPressure() const;              // p_rgh, Pa
    fields::ScalarField staticPressure() const;                // p, Pa
    const fields::ScalarField& voidFractionOld() const { return eps_old_; }
    Real time() const { return time_; }
    long stepCount() const { return step_; }
    // Superficial flux through each local internal face (LocalMesh order) and per patch.
    const std::vector<Real>& faceFlux() const { return flux_; }
    const std::vector<Real>& boundaryFlux(mesh::Patch patch) const {
        return boundary_flux_[static_cast<int>(patch)];
    }
    // Per owned cell: V (ε − ε⁰)/Δt + Σ_f F_f of the last step, m³/s.
    const std::vector<Real>& cellMassImbalance() const { return cell_imbalance_; }

    // One time step. Throws Fault (on every rank) if a solve diverges or a value turns
    // non-finite, naming the field, the cell and its position.
    StepReport step();

    std::string pressureSolverName() const;
    // The pressure solve in words for the log: KSP and preconditioner, and why the extruded
    // one is not used where it was not.
    std::string describePressureSolve() const;

private:
    void computeInletProfile();
    Real voidFractionRateOf(std::size_t cell, Real inv_dt) const {
        return use_eps_rate_ ? eps_rate_[cell] : (eps_[cell] - eps_old_[cell]) * inv_dt;
    }
    void initialiseFluxes();
    // Gauss gradients on owned cells, halo refreshed.
    void scalarGradient(const fields::ScalarField& phi, std::vector<Vec3>& gradient,
                        bool outlet_zero);
    void velocityGradient();
    void assembleMomentum();
    template <ConvectionScheme scheme>
    void assembleMomentumFaces();
    void solveMomentum(StepReport& report);
    void solveMomentumGaussSeidel(StepReport& report);
    void solveMomentumPetsc(StepReport& report);
    void computeHbyA();
    // The pressure matrix: rD and the cleared diagonals; the face coefficients are written in
    // the first corrector's face loop; then the outlet's, PETSc's copy and the preconditioner.
    void beginPressureMatrix();
    void finishPressureMatrix();
    template <bool new_flux_star, bool assemble>
    void pressureSourceFaces();
    template <bool last>
    void correctFluxFaces();
    void pressureCorrectors(StepReport& report);
    // Fills the report's global figures; returns the number of ranks with a non-finite value.
    int diagnostics(StepReport& report, int bad_here);
    // A diagnosis of the first owned cell with a non-finite velocity or pressure, or "".
    std::string findNonFinite(long step) const;
    [[noreturn]] void momentumFault(int component) const;
    [[noreturn]] void pressureFault(const linsolve::SolveReport& solve, int corrector,
                                    int non_orth) const;

    const fields::LocalMesh& mesh_;
    FluidSettings settings_;
    PisoControl piso_;
    Real nu_ = 0.0;
    Vec3 outlet_centre_ = Vec3::Zero();
    std::size_t n_owned_ = 0, n_local_ = 0;

    // cell fields (local)
    fields::VectorField u_, u_old_;
    fields::ScalarField p_; // kinematic p_rgh
    fields::ScalarField eps_, eps_old_, drag_, eps_rate_;
    bool use_eps_rate_ = false;
    fields::VectorField particle_velocity_, explicit_force_;
    std::vector<Vec3> grad_p_;
    bool pressure_gradient_current_ = false;        // grad_p_ is the Gauss gradient of p_
    std::vector<Real> grad_u_;                      // 9 per local cell, G[3i+j] = ∂_i u_j
    std::vector<Real> inverse_volume_;              // 1/V per owned cell: products, not divisions
    std::array<std::vector<Real>, 3> inverse_diag_; // 1/a_P per component, for the sweeps
    // Per owned row, the CSR slot of the cell a sweep relaxed just before it (the highest owned
    // column below the row going forward, the lowest above it going back), or the row's end.
    std::vector<std::int32_t> forward_latest_, backward_latest_;
    fields::ScalarField rD_;     // D = εV/a (local)
    fields::ScalarField eps_rD_; // ε D, the pressure equation's cell coefficient (local)
    fields::VectorField hbya_;
    fields::VectorField eps_hbya_; // ε HbyA, interpolated to the faces' F* (local)
    std::vector<Real> cell_imbalance_;
    std::vector<Real> cell_outflow_; // Σ|φ| per owned cell, for the Courant number

    // face fields
    std::vector<Real> flux_;
    std::array<std::vector<Real>, mesh::num_patches> boundary_flux_;
    std::vector<Vec3> inlet_superficial_;    // per local inlet face, ε u_b
    std::vector<Real> pressure_coefficient_; // ε_f D_f |S|²/(d·S) per internal face
    std::vector<Real> outlet_coefficient_;
    std::vector<Real> flux_star_, nonorth_flux_;
    std::vector<Real> outlet_flux_star_;
    bool fluxes_initialised_ = false;

    // momentum matrix (owned rows): per-component diagonal, shared off-diagonals, sources
    std::array<std::vector<Real>, 3> diag_; // [1] and [2] filled only with the slip wall
    // A component's momentum diagonal: without the slip wall the three are one.
    const Real* diagonal(int component) const {
        return diag_[settings_.slip_wall ? static_cast<std::size_t>(component) : 0].data();
    }
    std::vector<Real> diag_mean_;
    std::vector<Real> off_;    // CSR slots of LocalMesh
    std::vector<Vec3> source_; // without the pressure gradient
    std::vector<Vec3> momentum_rhs_;
    std::vector<double> reduction_buffer_;

    // pressure system
    std::vector<std::int32_t> pattern_start_;
    std::vector<std::int64_t> pattern_columns_;
    std::vector<std::int32_t> slot_value_; // CSR slot → value index
    std::vector<std::int32_t> diag_value_; // owned row → value index of its diagonal
    std::vector<double> matrix_values_;
    // Per face, the value indices its coefficient goes to (−1 where that side is not owned).
    struct FaceValues {
        std::int32_t owner_off = -1, neighbour_off = -1, neighbour_diagonal = -1;
    };
    std::vector<FaceValues> face_values_;
    std::vector<double> rhs_;
    std::unique_ptr<linsolve::SparseSolver> pressure_solver_;
    // The extruded preconditioner when the pressure solve uses it (null otherwise).
    std::unique_ptr<ExtrudedPreconditioner> extruded_;
    bool extruded_active_ = false;
    std::string extruded_reason_;
    std::unique_ptr<linsolve::SparseSolver> momentum_solver_;

    Real time_ = 0.0;
    long step_ = 0;
    Real inlet_area_ = 0.0;
};

} // namespace tubebed::fluid
