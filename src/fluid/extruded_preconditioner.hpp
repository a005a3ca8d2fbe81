#pragma once
// The pressure equation's preconditioner on an extruded mesh split into axial slabs: the exact
// inverse of the same finite-volume Laplacian with its face coefficients averaged per layer.
//
// The pressure matrix is A = Σ_f a_f (e_o − e_n)(e_o − e_n)ᵀ (plus the outlet's Dirichlet
// terms), a_f = (εD)_f g_f with g_f the geometric factor |S|²/(d·S). On a mesh whose layers
// are one cross-section extruded (the O-grid tubes), g_f = h_k g_xy for a lateral face of layer
// k and area_q / d_k for an axial one, so with the coefficients (εD)_f replaced by one value per
// layer (lateral) and per layer pair (axial) the operator is a Kronecker form,
//   P = Σ_k c_k h_k e_k e_kᵀ ⊗ A_xy + A_z(c) ⊗ M_xy,
// that the cross-section's generalized eigenvectors (A_xy V = M_xy V Λ, Vᵀ M_xy V = I) turn
// into one tridiagonal system along the tube per mode: P⁻¹ = (I ⊗ V) T⁻¹ (I ⊗ Vᵀ),
// T_m = A_z(c) + λ_m diag(c_k h_k). Since A and P are sums over the same faces, CG on P⁻¹A
// converges with a condition number at most max_f(a_f / p_f) / min_f(a_f / p_f): about 1 in
// single-phase flow (a_f ≈ Δt/ρ g_f), and the spread of ε across a layer in a bed.
//
// Cost per application: two dense cross-section products over this rank's layers (BLAS), one
// gather of the modal residual (cells_per_layer × layers values) and the tridiagonal sweeps,
// which every rank runs over the whole tube. Needs every rank to own whole layers (slab
// partitions); available() says whether it applies.
//
// A cross-section that a quarter turn about the axis maps onto itself (the O-grids) has modes
// that are even, odd or a pair under that turn: combining each orbit's four cells into those
// symmetry coordinates (an orthogonal map, O(cells), mesh/quarter_turn.hpp) splits the dense
// products into three blocks of n/4, n/4 and n/2, 3/8 of the multiply-adds. The same operator,
// the same inverse.

#include "core/types.hpp"
#include "fields/local_mesh.hpp"
#include "mesh/quarter_turn.hpp"

#include <Eigen/Dense>
#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace tubebed::fluid {

class ExtrudedPreconditioner {
public:
    // Collective: every rank learns whether all can use it. use_symmetry = false keeps the
    // dense cross-section products even where the quarter-turn symmetry would split them;
    // single_precision = false runs those products in double (the exact inverse to round-off,
    // for tests), instead of float (half the time; see the constructor).
    explicit ExtrudedPreconditioner(const fields::LocalMesh& mesh, bool use_symmetry = true,
                                    bool single_precision = true);

    bool available() const { return available_; }
    // Why not, when not available.
    const std::string& reason() const { return reason_; }
    int cellsPerLayer() const { return static_cast<int>(cpl_); }
    // "320 cross-section modes in blocks of 80, 80 and 160 by the quarter-turn symmetry", or
    // "… modes" when dense.
    std::string describeModes() const;
    // The sizes of the cross-section blocks (one block of cellsPerLayer() when dense).
    std::vector<int> blockSizes() const;

    // The matrix's face coefficients (per local face, as the fluid solver assembles them) and
    // the outlet's (per outlet face): the per-layer means and the tridiagonal factors.
    // Collective (one sum over ranks of 2 × layers + 1 values).
    void update(std::span<const Real> face_coefficient, std::span<const Real> outlet_coefficient);

    // z = P⁻¹ r on this rank's rows (owned cells in local order). Collective.
    void apply(std::span<const double> r, std::span<double> z) const;

private:
    void fail(const std::string& why);
    void blockProducts(bool into_modes, const double* in, double* out, int columns) const;
    // The quarter-turn blocks of S = M^{-1/2} A_xy M^{-1/2}, or false (then the dense modes).
    bool splitBySymmetry(const mesh::Mesh& global, const Eigen::VectorXd& inverse_root,
                         const Eigen::MatrixXd& s);

    const fields::LocalMesh* mesh_;
    bool available_ = false;
    std::string reason_;
    std::size_t cpl_ = 0;
    int layers_ = 0, first_layer_ = 0, my_layers_ = 0;
    std::vector<std::size_t> position_; // per owned cell: in-layer index + cpl · (layer − first)
    bool layer_ordered_ = false;        // position_ is the identity
    std::vector<Real> height_;          // per layer
    std::vector<Real> axial_factor_;    // per layer pair (k, k+1): g_f / area
    Real outlet_factor_ = 0;            // outlet g_f / area
    Eigen::MatrixXd modes_;             // V, cpl × cpl, Vᵀ M_xy V = I (dense)
    // With the quarter turn (mesh/quarter_turn.hpp): its map, M^{-1/2} per cell and per block
    // the orthonormal modes W_b (V = M^{-1/2} Q diag(W_b)); the modal order follows the blocks.
    std::optional<mesh::QuarterTurn> turn_;
    std::vector<Real> inverse_root_;
    std::array<Eigen::MatrixXd, 3> block_modes_;
    Eigen::VectorXd eigenvalues_; // Λ
    // Per-face classification for update(): the layer of a lateral face (or −1), the lower
    // layer of an axial face counted on this rank (or −1); and the geometric sums per class.
    std::vector<int> lateral_layer_, axial_layer_;
    std::vector<LocalIndex> face_bin_; // per face: its layer, layers + its pair, or 2 layers
    std::vector<double> layer_sums_;
    std::vector<Real> lateral_geometry_, axial_geometry_; // Σ g_f per layer / pair (global)
    Real outlet_geometry_ = 0;
    // Thomas factors per (mode, layer), mode fastest: 1 / pivot and the eliminated upper entry.
    std::vector<Real> inverse_pivot_, upper_;
    std::vector<Real> upper_previous_; // per mode, while the factors are built
    std::vector<Real> axial_coupling_; // per layer pair: the mean axial coefficient c g / area
    std::vector<int> counts_, displacements_; // of the gathered modal blocks, per rank
    mutable std::vector<Real> block_, modal_, gathered_, symmetric_;
    bool single_precision_ = true;
    std::array<std::vector<float>, 3> single_modes_; // the modes (per block) in single precision
    mutable std::vector<float> single_in_, single_out_;
};

} // namespace tubebed::fluid
