#pragma once
// Settings of the fluid solver, with their defaults (SI units). The defaults are the paper's
// single-phase setting: water, Ū = 0.137 m/s, Δt = 5e-4 s, two PISO correctors, the pressure
// tolerance of the OpenFOAM peer case (1e-6 absolute, 0.01 relative on the first corrector,
// 0 on the final one). The case file fills these in; tests construct them directly.

#include "core/types.hpp"

#include <string>
#include <string_view>

namespace tubebed::fluid {

enum class ConvectionScheme {
    upwind,         // first order, bounded
    linear,         // central, second order, unbounded (OpenFOAM "Gauss linear")
    linear_upwind,  // second-order upwind, unbounded
    limited_linear, // central limited toward upwind by a TVD limiter: bounded, second order
};
enum class InletProfile {
    uniform,   // the superficial velocity Ū on every inlet face
    parabolic, // 2Ū(1 − r²/R²), R the wall radius, rescaled so that its mean is exactly Ū
};
enum class MomentumSolver {
    gauss_seidel, // symmetric Gauss–Seidel sweeps, processor-block on several ranks
    petsc,        // PETSc KSP, options prefix momentum_ (default bcgs + block Jacobi/ILU)
};

// The pressure solve's preconditioner.
enum class PressurePreconditioner {
    automatic, // extruded where the mesh and the partition allow it, else PETSc's
    extruded,  // the exact inverse of the layer-averaged Laplacian (extruded_preconditioner.hpp)
    petsc,     // PETSc's, from the options (default GAMG)
};

std::string_view name(ConvectionScheme scheme);
std::string_view name(InletProfile profile);
std::string_view name(MomentumSolver solver);
// Throws InputError naming the valid choices.
ConvectionScheme convectionSchemeFromName(std::string_view text);
InletProfile inletProfileFromName(std::string_view text);
MomentumSolver momentumSolverFromName(std::string_view text);
PressurePreconditioner pressurePreconditionerFromName(std::string_view text);
std::string_view name(PressurePreconditioner preconditioner);

struct FluidSettings {
    Real density = 1000.0;         // kg/m³, > 0
    Real viscosity = 1e-3;         // Pa s (dynamic), > 0
    Vec3 gravity{0.0, 0.0, -9.81}; // m/s²
    Real inlet_velocity = 0.137;   // m/s, superficial (ε u), mean over the inlet, ≥ 0
    InletProfile inlet_profile = InletProfile::uniform;
    Real dt = 5e-4;                // s, > 0
    int n_correctors = 2;          // PISO pressure correctors, ≥ 1
    int n_non_orth_correctors = 0; // extra pressure solves per corrector, ≥ 0
    ConvectionScheme convection = ConvectionScheme::limited_linear;
    bool slip_wall = false; // true: zero shear and zero normal velocity at the wall

    // Pressure (PETSc KSP, options prefix pressure_; CG with the extruded preconditioner where it
    // applies, else GAMG).
    Real pressure_absolute_tolerance = 1e-6;      // normalised residual, > 0
    Real pressure_relative_tolerance = 0.01;      // all correctors but the final one, [0, 1)
    Real pressure_final_relative_tolerance = 0.0; // final corrector, [0, 1)
    int pressure_max_iterations = 1000;           // ≥ 1
    // Preconditioner rebuilt every this many steps (1 = every step, 0 = never after the
    // first), reused in between; the matrix pattern never changes.
    int pressure_rebuild_interval = 100;
    std::string pressure_options; // PETSc options text, e.g. "-pressure_pc_type hypre"
    PressurePreconditioner pressure_preconditioner = PressurePreconditioner::automatic;

    // Momentum (implicit, each velocity component on its own).
    MomentumSolver momentum_solver = MomentumSolver::gauss_seidel;
    Real momentum_absolute_tolerance = 1e-5; // normalised residual, > 0
    Real momentum_relative_tolerance = 0.0;  // [0, 1)
    int momentum_max_iterations = 100;       // sweeps or KSP iterations, ≥ 1

    // Throws InputError for a value out of range.
    void validate() const;
};

// Counters and "final solve" logic of the PISO loop (as OpenFOAM's pisoControl).
class PisoControl {
public:
    PisoControl(int correctors, int non_orth_correctors)
        : correctors_(correctors), non_orth_(non_orth_correctors) {}
    int correctors() const { return correctors_; }
    int nonOrthCorrectors() const { return non_orth_; }
    bool finalCorrector(int corrector) const { return corrector == correctors_ - 1; }
    bool finalNonOrth(int non_orth) const { return non_orth == non_orth_; }
    // The pressure solve that gets the final tolerance and ends the step.
    bool finalSolve(int corrector, int non_orth) const {
        return finalCorrector(corrector) && finalNonOrth(non_orth);
    }

private:
    int correctors_;
    int non_orth_;
};

} // namespace tubebed::fluid
