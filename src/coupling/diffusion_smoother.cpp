// Implicit diffusion smoothing by fixed-count Chebyshev iteration (see diffusion_smoother.hpp).

#include "coupling/diffusion_smoother.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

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
}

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

void DiffusionSmoother::smoothDeposit(std::span<Real> values, int components) const {
    const auto k = static_cast<std::size_t>(components);
    const std::size_t local = static_cast<std::size_t>(cells_->numLocal()) * k;
    const std::size_t owned = static_cast<std::size_t>(cells_->numOwned()) * k;
    if (values.size() != local)
        throw InternalError("diffusion smoothing: field size does not match the local cells");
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

} // namespace tubebed::coupling
