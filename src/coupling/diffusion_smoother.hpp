#pragma once
// Diffusion smoothing of cell fields over a pseudo-time τ = b²/4 with unit diffusivity (Sun &
// Xiao, J. Comput. Phys. 2015 / IJMF 72 (2015) 233: on an unbounded domain this is the Gaussian
// filter exp(−r²/b²), b the bandwidth in metres). Zero flux through every boundary patch (wall,
// inlet, outlet): the filter neither loses nor gains anything. M = cell volumes, A = the
// orthogonal finite-volume Laplacian (a_f = |S|²/(d·S) per internal face, symmetric, A·1 = 0).
// Two forms of one operator G:
//   deposit (extensive q, e.g. solid volume per cell, m³):  q ← G q;
//   sample  (intensive u, e.g. a velocity):                  u ← Gᵀ u,
// so depositing a particle quantity and sampling a field at the particle use the same kernel
// (Σ_c (G q)_c u_c = Σ_c q_c (Gᵀu)_c), which is what balances the drag exchange.
//
// Schemes (both fixed polynomials in the operator: linear, exactly transposed, no reductions at
// all — one halo exchange per matrix product — so the arithmetic per owned cell is the same on
// any partition; CG is not used because its dot products make the result non-linear in q and
// dependent on the partition through the reduction order):
// - heat_kernel (default): G = exp(−τ A M⁻¹), the exact solution of the semi-discrete diffusion
//   equation over τ, by its Chebyshev expansion on [0, X], X = τ · max_c 2 A_cc/V_c (Gershgorin
//   bound of M⁻¹A over the replicated mesh, the same on every rank). Truncated where the tail of
//   the coefficients is below the tolerance and normalised so that p(0) = 1: since 1ᵀA = 0 in
//   flux form, Σ_c (G q)_c = p(0) Σ_c q_c = Σ_c q_c to round-off. The expansion is stable
//   (|T_k| ≤ 1 on the spectrum) for any τ, unlike explicit Euler sub-steps (Δτ ≤ V/A_cc: ~100
//   steps at b = 12 mm on tube-32k, growing as 1/h²); its degree grows as √X ∝ b/h.
//   On an extruded mesh (every layer the same cross-section, straight axial faces: the O-grid
//   tubes) the operator is a Kronecker sum, M⁻¹A = I ⊗ M_xy⁻¹A_xy + M_z⁻¹A_z ⊗ I, so the exact
//   G = exp(−τ M_z⁻¹A_z) ⊗ exp(−τ M_xy⁻¹A_xy): a dense cross-section factor and a banded axial
//   one, each from a symmetric eigendecomposition at start-up (entrywise ≥ 0: no ripples). A
//   smoothing then gathers the active layers (those holding particle weights, and the axial
//   band around them) on every rank by one sum over ranks; the ranks share the dense
//   cross-section product by layers and gather the result, and each keeps its local cells: the
//   same arithmetic on any partition, and no cost where no particle is. A dense cross-section
//   factor on a section with the quarter-turn symmetry runs in its three blocks
//   (mesh/quarter_turn.hpp), 3/8 of the dense product's cost.
//   The Chebyshev expansion remains for other meshes.
// - implicit_euler: `steps` steps of (M + Δτ A) y = q, q ← q − Δτ A y (flux form: conserves
//   whatever y is), solved by Chebyshev iteration with Jacobi preconditioning and a fixed count
//   from the Gershgorin bounds [λ_min, 2 − λ_min], λ_min = min_c V_c/(V_c + Δτ A_cc). One step
//   has a heavy-tailed (screened Poisson) kernel and damps long waves only algebraically,
//   1/(1 + k²b²/4) against exp(−k²b²/4); it is kept for comparison with Sun & Xiao's scheme.

#include "core/types.hpp"
#include "coupling/cells.hpp"

#include <memory>
#include <span>
#include <vector>

namespace tubebed::coupling {

enum class DiffusionScheme { heat_kernel, implicit_euler };

struct DiffusionSmoothingSettings {
    Real bandwidth = 0.0; // b, m (the kernel is exp(−r²/b²) on an unbounded domain)
    DiffusionScheme scheme = DiffusionScheme::heat_kernel;
    int steps = 1; // implicit_euler only: steps over τ = b²/4
    // heat_kernel: tail of the Chebyshev coefficients dropped; implicit_euler: bound on the
    // error reduction of each solve. Conservation and partition independence do not depend on
    // it, only the kernel's shape (and the size of the negative ripples, ≤ tolerance · peak).
    Real tolerance = 1e-6;
    // heat_kernel: use the exact separable form where the mesh allows it (false: Chebyshev).
    bool separable = true;
};

class DiffusionSmoother {
public:
    DiffusionSmoother(const CouplingCells& cells, const DiffusionSmoothingSettings& settings);
    ~DiffusionSmoother();
    DiffusionSmoother(const DiffusionSmoother&) = delete;
    DiffusionSmoother& operator=(const DiffusionSmoother&) = delete;

    // Separable form only: the global layers [first, last] that hold the deposited values (and,
    // for sampling, where the result is read); outside them deposits are zero and samples are
    // not computed (left 0). Default: every layer; first > last: none.
    void setActiveLayers(int first, int last);
    bool isSeparable() const { return separable_ != nullptr; }
    // Separable form only: marks (1) the owned cells whose values smoothSample reads under the
    // active layers (those layers widened by the band; the rest of its input is ignored) and
    // returns true; false when every owned cell is read. mask: numLocal() entries.
    bool sampleInputMask(std::vector<char>& mask) const;
    // Cross-section modes the separable kernel keeps (0 when not separable).
    int crossSectionModes() const;
    // Whether the dense cross-section factor runs in the quarter turn's three blocks.
    bool crossSectionSplit() const;

    // values: numLocal() × components, interleaved. Reads the owned entries; on return the owned
    // entries hold the smoothed field and the halo entries are refreshed. Collective.
    void smoothDeposit(std::span<Real> values, int components) const;
    void smoothSample(std::span<Real> values, int components) const;
    // Separable form only: smoothSample of `input` into `output` (numLocal() × components each),
    // written on the active layers' cells only (the rest of `output` is left as it was): what a
    // sample at particles reads, without the copies of the whole field.
    void sampleActiveLayers(std::span<const Real> input, std::span<Real> output,
                            int components) const;

    // Matrix products (and halo exchanges) per smoothing of a field.
    int iterationsPerSolve() const { return iterations_; }
    Real pseudoTime() const { return tau_; } // τ = b²/4, m²
    Real lambdaMin() const { return lambda_min_; }

    struct Separable; // the two factors (diffusion_smoother.cpp)

private:
    // input and output may be the same; whole_output: also zero the cells outside the window.
    void separableSmooth(std::span<const Real> input, std::span<Real> output, int components,
                         bool deposit, bool whole_output) const;
    void solve(std::span<const Real> rhs, std::span<Real> solution, int components) const;
    // heat_kernel: values ← p(Op) values, Op = A M⁻¹ (deposit) or M⁻¹ A (sample).
    void heatKernel(std::span<Real> values, int components, bool deposit) const;
    void applyOperator(std::span<Real> v, std::span<Real> out, int components, bool deposit) const;
    void applyLaplacian(std::span<const Real> x, std::span<Real> result, int components) const;
    void exchange(std::span<Real> values, int components) const;

    const CouplingCells* cells_;
    DiffusionSmoothingSettings settings_;
    Real tau_ = 0, step_tau_ = 0;
    Real lambda_min_ = 1, lambda_max_ = 1;
    int iterations_ = 0, solve_iterations_ = 0;
    Real operator_bound_ = 0;            // L: Gershgorin bound of M⁻¹A's spectrum, 1/m²
    std::vector<Real> inverse_diagonal_; // per owned cell, 1 / (V + Δτ A_cc)
    std::vector<Real> inverse_volume_;   // per local cell, 1 / V
    Real spectrum_bound_ = 0;            // X = τ L
    std::vector<Real> coefficients_; // Chebyshev coefficients of exp(−X(1 − t)/2), c₀ halved
    mutable std::vector<Real> x_, r_, d_, w_, t0_, t1_, result_, product_;
    std::unique_ptr<Separable> separable_;
};

} // namespace tubebed::coupling
