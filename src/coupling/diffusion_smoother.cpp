// Implicit diffusion smoothing by fixed-count Chebyshev iteration (see diffusion_smoother.hpp).

#include "coupling/diffusion_smoother.hpp"

#include "core/error.hpp"
#include "mesh/quarter_turn.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cblas.h>
#include <cmath>
#include <cstdint>
#include <string>
#include <tuple>
#include <utility>

namespace tubebed::coupling {

namespace {

// Chebyshev coefficients (c₀ halved) of g(t) = exp(−X(1 − t)/2) on [−1, 1], i.e. of exp(−x) on
// x ∈ [0, X] with x = X(1 − t)/2, by interpolation at N Chebyshev nodes (N doubled until the
// last coefficients vanish); truncated where the dropped tail Σ|c_k| ≤ tolerance, and scaled so
// that Σ c_k = g(1) = 1 exactly in the coefficients (the total is then conserved).
std::vector<Real> heatKernelCoefficients(Real spectrum, Real tolerance) {
    if (!(spectrum > 0))
        return {1.0};
    std::vector<Real> c;
    for (int n = 64;; n *= 2) {
        c.assign(static_cast<std::size_t>(n), 0.0);
        for (int j = 0; j < n; ++j) {
            const Real theta = constants::pi * (j + 0.5) / n;
            const Real g = std::exp(-0.5 * spectrum * (1 - std::cos(theta)));
            for (int k = 0; k < n; ++k)
                c[static_cast<std::size_t>(k)] += 2.0 / n * g * std::cos(k * theta);
        }
        // Converged once the last coefficients are far below the tolerance (interpolation
        // noise sits near 1e-17, so a fixed tiny threshold would never be met).
        if (std::abs(c[c.size() - 1]) + std::abs(c[c.size() - 2]) < 1e-3 * tolerance || n >= 4096)
            break;
    }
    c[0] *= 0.5;
    Real tail = 0;
    std::size_t keep = c.size();
    while (keep > 1 && tail + std::abs(c[keep - 1]) <= tolerance)
        tail += std::abs(c[--keep]);
    c.resize(keep);
    Real sum = 0;
    for (const Real value : c)
        sum += value;
    for (Real& value : c)
        value /= sum;
    return c;
}

// c = op(a) b for column-major blocks, by the BLAS the system provides: OpenBLAS picks the
// machine's vector kernels at run time, 2.5 times Eigen's generic x86-64 speed on the
// cross-section products (320 × 320 by 320 × 360: 1.35 against 3.47 ms), while the rest of
// the code stays portable.
void blockProduct(const Eigen::MatrixXd& a, bool transpose, const Real* b, Eigen::Index columns,
                  Real* c) {
    const auto rows = static_cast<int>(transpose ? a.cols() : a.rows());
    const auto depth = static_cast<int>(transpose ? a.rows() : a.cols());
    cblas_dgemm(CblasColMajor, transpose ? CblasTrans : CblasNoTrans, CblasNoTrans, rows,
                static_cast<int>(columns), depth, 1.0, a.data(), static_cast<int>(a.rows()), b,
                depth, 0.0, c, rows);
}

} // namespace

// ---- the separable exact heat kernel (extruded meshes)

struct DiffusionSmoother::Separable {
    std::size_t cells_per_layer = 0;
    int layers = 0;
    // D_xy = exp(−τ A_xy M_xy⁻¹) = xy_left xy_right^T, truncated to the modes whose decay
    // exceeds 1e-15 (a few dozen of the cross-section's hundreds of cells at the default
    // bandwidth): the product costs 2 r instead of cpl multiply-adds per entry.
    // When 2 r ≥ cpl (a narrow bandwidth keeps most modes) the dense D_xy is cheaper.
    Eigen::MatrixXd xy_left;  // M^{1/2} V_r e^{−τΛ_r}
    Eigen::MatrixXd xy_right; // M^{−1/2} V_r
    Eigen::MatrixXd xy_dense; // D_xy itself when dense, columns summing to 1; else empty
    // Dense with the section's quarter turn (mesh/quarter_turn.hpp): D_xy's three diagonal
    // blocks in symmetry coordinates, the product then costing 3/8 of the dense one.
    std::optional<mesh::QuarterTurn> xy_turn;
    std::array<Eigen::MatrixXd, 3> xy_blocks;
    int xy_modes = 0;
    Eigen::MatrixXd deposit_z; // D_z, entries below 1e-13 of the largest dropped
    int band = 0;              // D_z(i, j) = 0 for |i − j| > band
    int first_active = 0, last_active = -1;
    int local_first_layer = 0, local_last_layer = -1; // layers holding this rank's local cells
    // Per local cell: its global layer and its index within the layer (computed once: the
    // divisions cost more than the copies they steer).
    std::vector<int> layer_of;
    std::vector<std::size_t> in_layer_of;
    mutable std::vector<Real> gathered, scratch;
    mutable std::vector<int> share_counts, share_displacements; // per rank, of a shared product
    mutable Eigen::MatrixXd modal, turned; // the cross-section product's stages, reused
};

namespace {

// exp(−τ A M⁻¹) for a symmetric A and diagonal M > 0, through S = M^{-1/2} A M^{-1/2} = V Λ Vᵀ:
// M^{1/2} V e^{−τΛ} Vᵀ M^{-1/2}, returned as its two factors over the modes whose decay is above
// `cut` (all of them for cut = 0). The constant mode (λ = 0) is always kept and the others are
// M-orthogonal to it, so a truncated kernel still conserves the total.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd>
kernelFactors(const Eigen::MatrixXd& a, const Eigen::VectorXd& m, Real tau, Real cut) {
    const Eigen::VectorXd root = m.cwiseSqrt();
    const Eigen::VectorXd inverse_root = root.cwiseInverse();
    const Eigen::MatrixXd s = inverse_root.asDiagonal() * a * inverse_root.asDiagonal();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(s);
    if (eigen.info() != Eigen::Success)
        throw InternalError("diffusion smoothing: eigendecomposition failed");
    const Eigen::VectorXd decay = (-tau * eigen.eigenvalues().cwiseMax(0.0)).array().exp();
    // Eigenvalues ascend, so the kept modes are the leading columns.
    Eigen::Index kept = 0;
    while (kept < decay.size() && decay[kept] > cut)
        ++kept;
    kept = std::max<Eigen::Index>(kept, 1);
    const auto modes = eigen.eigenvectors().leftCols(kept);
    Eigen::MatrixXd left = root.asDiagonal() * modes * decay.head(kept).asDiagonal();
    Eigen::MatrixXd right = inverse_root.asDiagonal() * modes;
    return {std::move(left), std::move(right)};
}

Eigen::MatrixXd depositKernel(const Eigen::MatrixXd& a, const Eigen::VectorXd& m, Real tau) {
    const auto [left, right] = kernelFactors(a, m, tau, 0.0);
    return left * right.transpose();
}

bool close(Real a, Real b) {
    return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

// The factors when the mesh is extruded (null otherwise): every lateral face coefficient over
// its layer height, every cross-section area and every axial coefficient over its area the
// same in all layers and columns (to 1e-9).
std::unique_ptr<DiffusionSmoother::Separable> makeSeparable(const mesh::Mesh& mesh, Real tau) {
    const auto cpl = static_cast<std::size_t>(mesh.cellsPerLayer());
    const int layers = mesh.numLayers();
    constexpr std::size_t max_dense = 3000; // a 3000² factor is 72 MB
    if (cpl == 0 || layers < 1 || cpl > max_dense || static_cast<std::size_t>(layers) > max_dense ||
        cpl * static_cast<std::size_t>(layers) != static_cast<std::size_t>(mesh.numCells()))
        return nullptr;
    const auto& z = mesh.layerZ();
    Eigen::VectorXd area(static_cast<Eigen::Index>(cpl)), height(layers);
    for (int l = 0; l < layers; ++l)
        height[l] = z[static_cast<std::size_t>(l) + 1] - z[static_cast<std::size_t>(l)];
    for (std::size_t c = 0; c < cpl; ++c)
        area[static_cast<Eigen::Index>(c)] = mesh.cellVolumes()[c] / height[0];
    for (std::size_t g = 0; g < cpl * static_cast<std::size_t>(layers); ++g)
        if (!close(mesh.cellVolumes()[g] / height[static_cast<Eigen::Index>(g / cpl)],
                   area[static_cast<Eigen::Index>(g % cpl)]))
            return nullptr;
    Eigen::MatrixXd a_xy =
        Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(cpl), static_cast<Eigen::Index>(cpl));
    Eigen::MatrixXd a_z = Eigen::MatrixXd::Zero(layers, layers);
    std::vector<Real> lateral_sum(cpl * static_cast<std::size_t>(layers), 0.0);
    std::vector<Real> axial(static_cast<std::size_t>(layers), -1.0); // per layer pair (l, l+1)
    for (GlobalId f = 0; f < mesh.numInternalFaces(); ++f) {
        const auto o = static_cast<std::size_t>(mesh.owner()[static_cast<std::size_t>(f)]);
        const auto n = static_cast<std::size_t>(mesh.neighbour()[static_cast<std::size_t>(f)]);
        const Real coefficient = faceCoefficient(mesh, f);
        const std::size_t lo = o / cpl, ln = n / cpl, co = o % cpl, cn = n % cpl;
        if (lo == ln) {
            const Real per_height = coefficient / height[static_cast<Eigen::Index>(lo)];
            lateral_sum[o] += per_height;
            lateral_sum[n] += per_height;
            if (lo == 0) {
                const auto i = static_cast<Eigen::Index>(co), j = static_cast<Eigen::Index>(cn);
                a_xy(i, i) += per_height;
                a_xy(j, j) += per_height;
                a_xy(i, j) -= per_height;
                a_xy(j, i) -= per_height;
            }
        } else {
            if (co != cn || (lo + 1 != ln && ln + 1 != lo))
                return nullptr;
            const std::size_t lower = std::min(lo, ln);
            const Real per_area = coefficient / area[static_cast<Eigen::Index>(co)];
            if (axial[lower] < 0)
                axial[lower] = per_area;
            else if (!close(axial[lower], per_area))
                return nullptr;
        }
    }
    for (std::size_t g = cpl; g < lateral_sum.size(); ++g)
        if (!close(lateral_sum[g], lateral_sum[g % cpl]) &&
            std::abs(lateral_sum[g] - lateral_sum[g % cpl]) > 1e-12 * lateral_sum[g % cpl])
            return nullptr;
    for (int l = 0; l + 1 < layers; ++l) {
        const Real g = axial[static_cast<std::size_t>(l)];
        if (!(g > 0))
            return nullptr;
        a_z(l, l) += g;
        a_z(l + 1, l + 1) += g;
        a_z(l, l + 1) -= g;
        a_z(l + 1, l) -= g;
    }

    auto separable = std::make_unique<DiffusionSmoother::Separable>();
    separable->cells_per_layer = cpl;
    separable->layers = layers;
    separable->first_active = 0;
    separable->last_active = layers - 1;
    std::tie(separable->xy_left, separable->xy_right) = kernelFactors(a_xy, area, tau, 1e-15);
    separable->xy_modes = static_cast<int>(separable->xy_left.cols());
    if (2 * static_cast<std::size_t>(separable->xy_modes) >= cpl) {
        Eigen::MatrixXd& d = separable->xy_dense;
        d = separable->xy_left * separable->xy_right.transpose();
        d = d.cwiseMax(0.0); // exp(−τL) of a graph Laplacian is ≥ 0: clear round-off below 0
        for (Eigen::Index j = 0; j < d.cols(); ++j)
            d.col(j) /= d.col(j).sum();
        separable->xy_left.resize(0, 0);
        separable->xy_right.resize(0, 0);
        // D_xy commutes with the turn up to round-off (1e-12 of its largest entry allows for
        // the clipping and normalization above, which act alike on every orbit).
        if (std::optional<mesh::QuarterTurn> turn = mesh::QuarterTurn::find(mesh))
            if (auto blocks = turn->split(d, 1e-12)) {
                separable->xy_turn = std::move(turn);
                separable->xy_blocks = std::move(*blocks);
            }
    }
    separable->deposit_z = depositKernel(a_z, height, tau);
    // Drop the axial tail (≤ 1e-13 of the peak) to get a band; then make every column sum to 1
    // exactly, so that the total deposited is conserved to round-off.
    Eigen::MatrixXd& dz = separable->deposit_z;
    const Real cut = 1e-13 * dz.cwiseAbs().maxCoeff();
    for (int j = 0; j < layers; ++j)
        for (int i = 0; i < layers; ++i) {
            if (std::abs(dz(i, j)) <= cut)
                dz(i, j) = 0;
            else
                separable->band = std::max(separable->band, std::abs(i - j));
        }
    dz = dz.cwiseMax(0.0); // exp(−τL) of a graph Laplacian is ≥ 0: clear round-off below 0
    for (Eigen::Index j = 0; j < dz.cols(); ++j)
        dz.col(j) /= dz.col(j).sum();
    return separable;
}

} // namespace

DiffusionSmoother::DiffusionSmoother(const CouplingCells& cells,
                                     const DiffusionSmoothingSettings& settings)
    : cells_(&cells), settings_(settings) {
    if (!(settings.bandwidth >= 0) || settings.steps < 1 || !(settings.tolerance > 0) ||
        !(settings.tolerance < 1))
        throw InputError("diffusion smoothing: needs bandwidth ≥ 0, steps ≥ 1 and a tolerance in "
                         "(0, 1), got bandwidth " +
                         std::to_string(settings.bandwidth) + ", steps " +
                         std::to_string(settings.steps) + ", tolerance " +
                         std::to_string(settings.tolerance));
    tau_ = 0.25 * settings.bandwidth * settings.bandwidth;
    step_tau_ = tau_ / settings.steps;

    const mesh::Mesh& mesh = cells.mesh();
    const auto& diagonal = cells.globalDiagonal();
    lambda_min_ = 1.0;
    Real operator_bound = 0; // Gershgorin bound of M⁻¹A
    for (std::size_t c = 0; c < diagonal.size(); ++c) {
        const Real v = mesh.cellVolumes()[c];
        lambda_min_ = std::min(lambda_min_, v / (v + step_tau_ * diagonal[c]));
        operator_bound = std::max(operator_bound, 2 * diagonal[c] / v);
    }
    lambda_max_ = 2.0 - lambda_min_;
    if (lambda_min_ >= 1.0) {
        solve_iterations_ = 1; // no smoothing: the preconditioner is the exact inverse
    } else {
        const Real kappa = lambda_max_ / lambda_min_;
        const Real sigma = (std::sqrt(kappa) - 1) / (std::sqrt(kappa) + 1);
        solve_iterations_ = std::max(
            1, static_cast<int>(std::ceil(std::log(2 / settings.tolerance) / -std::log(sigma))));
    }
    operator_bound_ = operator_bound;
    spectrum_bound_ = tau_ * operator_bound;
    coefficients_ = heatKernelCoefficients(spectrum_bound_, settings.tolerance);
    iterations_ = settings.scheme == DiffusionScheme::heat_kernel
                      ? static_cast<int>(coefficients_.size()) - 1
                      : settings.steps * solve_iterations_;
    inverse_volume_.resize(static_cast<std::size_t>(cells.numLocal()));
    for (std::size_t c = 0; c < inverse_volume_.size(); ++c)
        inverse_volume_[c] = 1 / cells.volume(static_cast<LocalIndex>(c));
    const auto owned = static_cast<std::size_t>(cells.numOwned());
    inverse_diagonal_.resize(owned);
    for (std::size_t c = 0; c < owned; ++c) {
        const auto global = static_cast<std::size_t>(cells.globalOf(static_cast<LocalIndex>(c)));
        inverse_diagonal_[c] =
            1 / (cells.volume(static_cast<LocalIndex>(c)) + step_tau_ * diagonal[global]);
    }
    if (settings.separable && settings.scheme == DiffusionScheme::heat_kernel && tau_ > 0)
        separable_ = makeSeparable(mesh, tau_);
    if (separable_) {
        const auto cpl = separable_->cells_per_layer;
        separable_->local_first_layer = separable_->layers;
        separable_->layer_of.resize(static_cast<std::size_t>(cells.numLocal()));
        separable_->in_layer_of.resize(static_cast<std::size_t>(cells.numLocal()));
        for (LocalIndex l = 0; l < cells.numLocal(); ++l) {
            const auto global = static_cast<std::size_t>(cells.globalOf(l));
            const auto layer = static_cast<int>(global / cpl);
            separable_->layer_of[static_cast<std::size_t>(l)] = layer;
            separable_->in_layer_of[static_cast<std::size_t>(l)] = global % cpl;
            separable_->local_first_layer = std::min(separable_->local_first_layer, layer);
            separable_->local_last_layer = std::max(separable_->local_last_layer, layer);
        }
    }
}

DiffusionSmoother::~DiffusionSmoother() = default;

void DiffusionSmoother::exchange(std::span<Real> values, int components) const {
    cells_->halo().exchange(values, components);
}

namespace {

// (A x)_c = Σ_f a_f (x_c − x_n) over the owned rows, K components per cell, accumulated in
// registers in the cell's fixed face order (the same on every partition).
template <std::size_t K>
void laplacianRows(const CouplingCells& cells, const Real* x, Real* result, std::size_t owned) {
    const std::int32_t* start = cells.face_start.data();
    const LocalIndex* neighbour = cells.face_neighbour.data();
    const Real* coefficient = cells.face_coefficient.data();
    for (std::size_t c = 0; c < owned; ++c) {
        Real sum[K] = {};
        const Real* xc = x + c * K;
        for (auto f = static_cast<std::size_t>(start[c]);
             f < static_cast<std::size_t>(start[c + 1]); ++f) {
            const Real* xn = x + static_cast<std::size_t>(neighbour[f]) * K;
            const Real a = coefficient[f];
            for (std::size_t j = 0; j < K; ++j)
                sum[j] += a * (xc[j] - xn[j]);
        }
        for (std::size_t j = 0; j < K; ++j)
            result[c * K + j] = sum[j];
    }
}

void laplacianRows(const CouplingCells& cells, const Real* x, Real* result, std::size_t owned,
                   std::size_t k) {
    for (std::size_t c = 0; c < owned; ++c) {
        for (std::size_t j = 0; j < k; ++j)
            result[c * k + j] = 0;
        for (auto f = static_cast<std::size_t>(cells.face_start[c]);
             f < static_cast<std::size_t>(cells.face_start[c + 1]); ++f) {
            const auto n = static_cast<std::size_t>(cells.face_neighbour[f]);
            const Real a = cells.face_coefficient[f];
            for (std::size_t j = 0; j < k; ++j)
                result[c * k + j] += a * (x[c * k + j] - x[n * k + j]);
        }
    }
}

} // namespace

void DiffusionSmoother::applyLaplacian(std::span<const Real> x, std::span<Real> result,
                                       int components) const {
    const auto owned = static_cast<std::size_t>(cells_->numOwned());
    switch (components) {
    case 1:
        return laplacianRows<1>(*cells_, x.data(), result.data(), owned);
    case 3:
        return laplacianRows<3>(*cells_, x.data(), result.data(), owned);
    case 7:
        return laplacianRows<7>(*cells_, x.data(), result.data(), owned);
    case 12:
        return laplacianRows<12>(*cells_, x.data(), result.data(), owned);
    default:
        return laplacianRows(*cells_, x.data(), result.data(), owned,
                             static_cast<std::size_t>(components));
    }
}

// Chebyshev iteration for (M + Δτ A) y = rhs on the owned rows, from y = 0 (Saad, Iterative
// Methods for Sparse Linear Systems, 2nd ed., Alg. 12.1, with the Jacobi preconditioner).
void DiffusionSmoother::solve(std::span<const Real> rhs, std::span<Real> solution,
                              int components) const {
    const auto k = static_cast<std::size_t>(components);
    const auto owned = static_cast<std::size_t>(cells_->numOwned());
    const std::size_t local = static_cast<std::size_t>(cells_->numLocal()) * k;
    r_.assign(local, 0.0);
    d_.assign(local, 0.0);
    w_.assign(local, 0.0);
    const Real theta = 0.5 * (lambda_max_ + lambda_min_);
    const Real delta = 0.5 * (lambda_max_ - lambda_min_);
    for (std::size_t i = 0; i < owned * k; ++i) {
        r_[i] = rhs[i];
        d_[i] = inverse_diagonal_[i / k] * r_[i] / theta;
        solution[i] = 0;
    }
    if (delta <= 0) {
        for (std::size_t i = 0; i < owned * k; ++i)
            solution[i] = d_[i];
        return;
    }
    const Real sigma1 = theta / delta;
    Real rho = 1 / sigma1;
    for (int iteration = 1;; ++iteration) {
        for (std::size_t i = 0; i < owned * k; ++i)
            solution[i] += d_[i];
        if (iteration == solve_iterations_)
            break;
        exchange(d_, components);
        applyLaplacian(d_, w_, components);
        const Real rho_next = 1 / (2 * sigma1 - rho);
        for (std::size_t i = 0; i < owned * k; ++i) {
            const std::size_t c = i / k;
            r_[i] -= cells_->volume(static_cast<LocalIndex>(c)) * d_[i] + step_tau_ * w_[i];
            d_[i] = rho_next * rho * d_[i] + 2 * rho_next / delta * inverse_diagonal_[c] * r_[i];
        }
        rho = rho_next;
    }
}

void DiffusionSmoother::applyOperator(std::span<Real> v, std::span<Real> out, int components,
                                      bool deposit) const {
    const auto k = static_cast<std::size_t>(components);
    const auto local = static_cast<std::size_t>(cells_->numLocal());
    const auto owned = static_cast<std::size_t>(cells_->numOwned());
    exchange(v, components);
    if (deposit) {
        w_.resize(local * k);
        for (std::size_t c = 0; c < local; ++c)
            for (std::size_t j = 0; j < k; ++j)
                w_[c * k + j] = v[c * k + j] * inverse_volume_[c];
        applyLaplacian(w_, out, components);
    } else {
        applyLaplacian(v, out, components);
        for (std::size_t c = 0; c < owned; ++c)
            for (std::size_t j = 0; j < k; ++j)
                out[c * k + j] *= inverse_volume_[c];
    }
}

// Σ' c_k T_k(t(Op)) v with t(Op) = I − (2/L) Op, L the bound of Op's spectrum, by the three-term
// recurrence T_{k+1} = 2 t T_k − T_{k−1}.
void DiffusionSmoother::heatKernel(std::span<Real> values, int components, bool deposit) const {
    const auto k = static_cast<std::size_t>(components);
    const std::size_t local = static_cast<std::size_t>(cells_->numLocal()) * k;
    const std::size_t owned = static_cast<std::size_t>(cells_->numOwned()) * k;
    const std::size_t degree = coefficients_.size() - 1;
    if (degree == 0)
        return;
    const Real scale = 2 / operator_bound_;
    // Scratch kept between calls: fresh large buffers cost page faults on every smoothing.
    std::vector<Real>& result = result_;
    std::vector<Real>& product = product_;
    result.resize(owned);
    product.resize(local);
    t0_.assign(values.begin(), values.end());
    for (std::size_t i = 0; i < owned; ++i)
        result[i] = coefficients_[0] * t0_[i];
    applyOperator(t0_, product, components, deposit);
    t1_.resize(local);
    for (std::size_t i = 0; i < owned; ++i) {
        t1_[i] = t0_[i] - scale * product[i];
        result[i] += coefficients_[1] * t1_[i];
    }
    for (std::size_t m = 2; m <= degree; ++m) {
        applyOperator(t1_, product, components, deposit);
        for (std::size_t i = 0; i < owned; ++i) {
            const Real next = 2 * (t1_[i] - scale * product[i]) - t0_[i];
            t0_[i] = t1_[i];
            t1_[i] = next;
            result[i] += coefficients_[m] * next;
        }
    }
    for (std::size_t i = 0; i < owned; ++i)
        values[i] = result[i];
}

bool DiffusionSmoother::crossSectionSplit() const {
    return separable_ && separable_->xy_turn.has_value();
}

int DiffusionSmoother::crossSectionModes() const {
    return separable_ ? separable_->xy_modes : 0;
}

bool DiffusionSmoother::sampleInputMask(std::vector<char>& mask) const {
    if (!separable_)
        return false;
    const Separable& s = *separable_;
    const int lo = std::max(0, s.first_active - s.band);
    const int hi = std::min(s.layers - 1, s.last_active + s.band);
    const auto owned = static_cast<std::size_t>(cells_->numOwned());
    mask.assign(static_cast<std::size_t>(cells_->numLocal()), 0);
    for (std::size_t l = 0; l < owned; ++l)
        mask[l] = s.layer_of[l] >= lo && s.layer_of[l] <= hi ? 1 : 0;
    return true;
}

void DiffusionSmoother::setActiveLayers(int first, int last) {
    if (!separable_)
        return;
    separable_->first_active = std::max(first, 0);
    separable_->last_active = std::min(last, separable_->layers - 1);
}

// Deposit: input on the active layers, output on them widened by the band; sample: output on
// the active layers, input widened by the band. Every rank fills its owned cells of the input
// window into a global buffer (zeros elsewhere) and one sum over ranks makes it whole (each entry
// comes from one rank plus zeros: exact). The dense cross-section product is the cost, and the
// ranks share it: each applies it to its share of the window's layers (a deposit's input, a
// sample's output after the axial factor) and one gather hands every rank the whole window; the
// cheap axial factor each rank applies where it needs it. A deposit applies D_z ⊗ D_xy as xy then
// z, a sample its transpose as z then xy, on any partition: every entry's arithmetic is the same
// whatever the rank count, and a bed inside one rank's slab no longer leaves the others idle.
void DiffusionSmoother::separableSmooth(std::span<const Real> input, std::span<Real> values,
                                        int components, bool deposit, bool whole_output) const {
    const Separable& s = *separable_;
    const auto k = static_cast<std::size_t>(components);
    const std::size_t cpl = s.cells_per_layer;
    const auto local = static_cast<std::size_t>(cells_->numLocal());
    const auto owned = static_cast<std::size_t>(cells_->numOwned());
    const int active_lo = s.first_active, active_hi = s.last_active;
    const auto layerOf = [&s](std::size_t l) { return s.layer_of[l]; };
    if (active_hi < active_lo) {
        if (whole_output)
            std::fill(values.begin(), values.end(), 0.0);
        return;
    }
    const int wide_lo = std::max(0, active_lo - s.band);
    const int wide_hi = std::min(s.layers - 1, active_hi + s.band);
    const int in_lo = deposit ? active_lo : wide_lo, in_hi = deposit ? active_hi : wide_hi;
    const int out_lo = deposit ? wide_lo : active_lo, out_hi = deposit ? wide_hi : active_hi;
    const auto in_layers = static_cast<std::size_t>(in_hi - in_lo + 1);
    const auto out_layers = static_cast<std::size_t>(out_hi - out_lo + 1);
    const std::size_t layer_size = cpl * k;
    const parallel::Communicator& comm = cells_->halo().comm();
    const int ranks = comm.size(), rank = comm.rank();

    // Layer-major, and within a layer component-major: a layer is a cpl × k column-major block,
    // so consecutive layers form one cpl × (layers·k) matrix and the cross-section factor is a
    // single matrix product over all of them (per-layer products with k ≤ 12 columns ran at a
    // fraction of the speed).
    const auto layerBlock = [&](std::vector<Real>& data, int first_layer, int count) {
        return Eigen::Map<Eigen::MatrixXd>(
            data.data() + static_cast<std::size_t>(first_layer) * layer_size,
            static_cast<Eigen::Index>(cpl),
            static_cast<Eigen::Index>(count) * static_cast<Eigen::Index>(k));
    };
    // D_xy (deposit) or its transpose (sample) on a block of layers, in place.
    const auto crossSection = [&s](Eigen::Map<Eigen::MatrixXd>&& block, bool forward) {
        const Eigen::Index columns = block.cols();
        if (s.xy_turn) {
            const mesh::QuarterTurn& turn = *s.xy_turn;
            const auto rows = static_cast<int>(block.rows());
            s.modal.resize(block.rows(), columns);
            s.turned.resize(block.rows(), columns);
            turn.toSymmetry(block.data(), s.modal.data(), static_cast<int>(columns));
            for (std::size_t b = 0; b < s.xy_blocks.size(); ++b) {
                const mesh::QuarterTurn::Block& part = turn.blocks()[b];
                cblas_dgemm(CblasColMajor, forward ? CblasNoTrans : CblasTrans, CblasNoTrans,
                            part.size, static_cast<int>(columns), part.size, 1.0,
                            s.xy_blocks[b].data(), part.size, s.modal.data() + part.offset, rows,
                            0.0, s.turned.data() + part.offset, rows);
            }
            turn.fromSymmetry(s.turned.data(), block.data(), static_cast<int>(columns));
        } else if (s.xy_dense.size() > 0) {
            s.modal.resize(block.rows(), columns);
            blockProduct(s.xy_dense, !forward, block.data(), columns, s.modal.data());
            block = s.modal;
        } else {
            const Eigen::MatrixXd& first = forward ? s.xy_right : s.xy_left;
            const Eigen::MatrixXd& second = forward ? s.xy_left : s.xy_right;
            s.modal.resize(first.cols(), columns);
            blockProduct(first, true, block.data(), columns, s.modal.data());
            blockProduct(second, false, s.modal.data(), columns, block.data());
        }
    };
    // Rank r's share of the window's layers [lo, hi] starts at layer shareStart(lo, hi, r).
    const auto shareStart = [ranks](int lo, int hi, int r) {
        return lo + static_cast<int>(static_cast<std::int64_t>(hi - lo + 1) * r / ranks);
    };
    // The cross-section product on this rank's share of a window, then every share everywhere.
    const auto shareCrossSection = [&](std::vector<Real>& data, int lo, int hi, bool forward) {
        const int first = shareStart(lo, hi, rank), next = shareStart(lo, hi, rank + 1);
        if (next > first)
            crossSection(layerBlock(data, first - lo, next - first), forward);
        if (ranks == 1)
            return;
        std::vector<int>& counts = s.share_counts;
        std::vector<int>& displacements = s.share_displacements;
        counts.resize(static_cast<std::size_t>(ranks));
        displacements.resize(static_cast<std::size_t>(ranks));
        for (int r = 0; r < ranks; ++r) {
            const int begin = shareStart(lo, hi, r) - lo, end = shareStart(lo, hi, r + 1) - lo;
            displacements[static_cast<std::size_t>(r)] = begin * static_cast<int>(layer_size);
            counts[static_cast<std::size_t>(r)] = (end - begin) * static_cast<int>(layer_size);
        }
        comm.allgathervInPlace(
            std::span<double>(data.data(), static_cast<std::size_t>(hi - lo + 1) * layer_size),
            counts, displacements);
    };
    std::vector<Real>& in = s.gathered;
    in.assign(in_layers * layer_size, 0.0);
    for (std::size_t l = 0; l < owned; ++l) {
        const int layer = layerOf(l);
        if (layer < in_lo || layer > in_hi)
            continue;
        const std::size_t c = s.in_layer_of[l];
        Real* block = in.data() + static_cast<std::size_t>(layer - in_lo) * layer_size + c;
        for (std::size_t j = 0; j < k; ++j)
            block[j * cpl] = input[l * k + j];
    }
    comm.sumInPlace(std::span<double>(in));

    std::vector<Real>& out = s.scratch;
    out.assign(out_layers * layer_size, 0.0);
    // D_z (deposit) or its transpose (sample) from `in` into the output layers [row_lo, row_hi].
    // One BLAS product: out's rows (layers) [row_lo, row_hi] = in's layers within the band of
    // them times D_z's block (transposed for a deposit: D_z(row, col) weighs in's layer col).
    const auto axial = [&](int row_lo, int row_hi) {
        if (row_hi < row_lo)
            return;
        const int col_lo = std::max(in_lo, row_lo - s.band);
        const int col_hi = std::min(in_hi, row_hi + s.band);
        if (col_hi < col_lo)
            return;
        const auto ld = static_cast<Eigen::Index>(s.deposit_z.rows());
        const Real* weights = deposit ? s.deposit_z.data() + row_lo + col_lo * ld
                                      : s.deposit_z.data() + col_lo + row_lo * ld;
        cblas_dgemm(CblasColMajor, CblasNoTrans, deposit ? CblasTrans : CblasNoTrans,
                    static_cast<int>(layer_size), row_hi - row_lo + 1, col_hi - col_lo + 1, 1.0,
                    in.data() + static_cast<std::size_t>(col_lo - in_lo) * layer_size,
                    static_cast<int>(layer_size), weights, static_cast<int>(ld), 0.0,
                    out.data() + static_cast<std::size_t>(row_lo - out_lo) * layer_size,
                    static_cast<int>(layer_size));
    };
    if (deposit) {
        shareCrossSection(in, in_lo, in_hi, true);
        axial(std::max(out_lo, s.local_first_layer), std::min(out_hi, s.local_last_layer));
    } else {
        axial(shareStart(out_lo, out_hi, rank), shareStart(out_lo, out_hi, rank + 1) - 1);
        shareCrossSection(out, out_lo, out_hi, false);
    }
    for (std::size_t l = 0; l < local; ++l) {
        const int layer = layerOf(l);
        Real* destination = values.data() + l * k;
        if (layer < out_lo || layer > out_hi) {
            if (whole_output)
                std::fill_n(destination, k, 0.0);
            continue;
        }
        const std::size_t c = s.in_layer_of[l];
        const Real* block = out.data() + static_cast<std::size_t>(layer - out_lo) * layer_size + c;
        for (std::size_t j = 0; j < k; ++j)
            destination[j] = block[j * cpl];
    }
}

void DiffusionSmoother::smoothDeposit(std::span<Real> values, int components) const {
    const auto k = static_cast<std::size_t>(components);
    const std::size_t local = static_cast<std::size_t>(cells_->numLocal()) * k;
    const std::size_t owned = static_cast<std::size_t>(cells_->numOwned()) * k;
    if (values.size() != local)
        throw InternalError("diffusion smoothing: field size does not match the local cells");
    if (separable_) {
        separableSmooth(values, values, components, true, true);
        return;
    }
    if (tau_ > 0 && settings_.scheme == DiffusionScheme::heat_kernel) {
        heatKernel(values, components, true);
    } else if (tau_ > 0) {
        x_.assign(local, 0.0);
        std::vector<Real> flux(local, 0.0);
        for (int step = 0; step < settings_.steps; ++step) {
            solve(values, x_, components);
            exchange(x_, components);
            applyLaplacian(x_, flux, components);
            for (std::size_t i = 0; i < owned; ++i)
                values[i] -= step_tau_ * flux[i];
        }
    }
    exchange(values, components);
}

void DiffusionSmoother::smoothSample(std::span<Real> values, int components) const {
    const auto k = static_cast<std::size_t>(components);
    const std::size_t local = static_cast<std::size_t>(cells_->numLocal()) * k;
    const std::size_t owned = static_cast<std::size_t>(cells_->numOwned()) * k;
    if (values.size() != local)
        throw InternalError("diffusion smoothing: field size does not match the local cells");
    if (separable_) {
        separableSmooth(values, values, components, false, true);
        return;
    }
    exchange(values, components);
    if (tau_ > 0 && settings_.scheme == DiffusionScheme::heat_kernel) {
        heatKernel(values, components, false);
        exchange(values, components);
    } else if (tau_ > 0) {
        std::vector<Real> laplacian(local, 0.0);
        std::vector<Real> correction(local, 0.0);
        for (int step = 0; step < settings_.steps; ++step) {
            applyLaplacian(values, laplacian, components);
            solve(laplacian, correction, components);
            for (std::size_t i = 0; i < owned; ++i)
                values[i] -= step_tau_ * correction[i];
            exchange(values, components);
        }
    }
}

void DiffusionSmoother::sampleActiveLayers(std::span<const Real> input, std::span<Real> output,
                                           int components) const {
    const std::size_t local =
        static_cast<std::size_t>(cells_->numLocal()) * static_cast<std::size_t>(components);
    if (!separable_ || input.size() != local || output.size() != local)
        throw InternalError("diffusion smoothing: sampleActiveLayers needs the separable form and "
                            "fields of the local cells");
    separableSmooth(input, output, components, false, false);
}

} // namespace tubebed::coupling
