// Momentum predictor: assembly of the implicit matrix (time, upwind convection, orthogonal
// diffusion, drag) with the explicit parts in the source (higher-order convection correction,
// non-orthogonal and transpose viscous terms, drag toward u_p, explicit force), and its
// solution per velocity component by symmetric Gauss–Seidel or PETSc KSP.
#include "core/error.hpp"
#include "fluid/fluid_solver.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tubebed::fluid {

namespace {
inline std::size_t idx(std::int64_t i) {
    return static_cast<std::size_t>(i);
}
constexpr int wall = static_cast<int>(mesh::Patch::wall);
constexpr int inlet = static_cast<int>(mesh::Patch::inlet);

// Gradient of velocity component j at a cell: (∂_0 u_j, ∂_1 u_j, ∂_2 u_j).
inline Vec3 componentGradient(const Real* g, int j) {
    return Vec3(g[j], g[3 + j], g[6 + j]);
}

// Face value of one component by the chosen scheme, given the upwind cell C and downwind D;
// lambda is the linear interpolation's weight of D (φ_linear = φ_C + λ (φ_D − φ_C)).
// The scheme is a template parameter so that the linear and upwind loops load no geometry.
template <ConvectionScheme scheme>
inline Real faceValue(Real phi_c, Real phi_d, Real phi_linear, Real lambda, const Vec3& grad_c,
                      const Vec3& d, const Vec3& to_face) {
    if constexpr (scheme == ConvectionScheme::upwind) {
        return phi_c;
    } else if constexpr (scheme == ConvectionScheme::linear) {
        return phi_linear;
    } else if constexpr (scheme == ConvectionScheme::linear_upwind) {
        return phi_c + grad_c.dot(to_face);
    } else {
        // OpenFOAM's limitedLinear(1): r = 2 d·∇φ_C / Δ − 1 with Δ = φ_D − φ_C, ψ = clamp(2r, 0,
        // 1), φ_f = φ_C + ψ λ Δ with λ Δ = φ_linear − φ_C. Without the division: ψ Δ is 2r Δ =
        // 4 d·∇φ_C − 2Δ clamped to the interval between 0 and Δ (0 when Δ = 0, as the limit).
        const Real difference = phi_d - phi_c;
        const Real scaled = 4.0 * d.dot(grad_c) - 2.0 * difference;
        const Real limited =
            std::clamp(scaled, std::min(difference, 0.0), std::max(difference, 0.0));
        return phi_c + lambda * limited;
    }
}

} // namespace

template <ConvectionScheme scheme>
void FluidSolver::assembleMomentumFaces() {
    // The faces come sorted by owner: its sums stay in registers while the owner repeats.
    std::size_t current = n_owned_;
    Real owner_diagonal = 0, owner_source[3] = {0, 0, 0};
    const auto flush = [&] {
        if (current >= n_owned_)
            return;
        diag_[0][current] += owner_diagonal;
        source_[current] += Vec3(owner_source[0], owner_source[1], owner_source[2]);
    };
    for (std::size_t f = 0; f < mesh_.numFaces(); ++f) {
        const auto o = idx(mesh_.face_owner[f]), n = idx(mesh_.face_neighbour[f]);
        if (o != current) {
            flush();
            current = o;
            owner_diagonal = owner_source[0] = owner_source[1] = owner_source[2] = 0;
        }
        const Real w = mesh_.face_weight[f];
        const Real flux = flux_[f];
        const Real gamma = nu_ * (w * eps_[o] + (1 - w) * eps_[n]);
        const Real diffusion = gamma * mesh_.face_delta[f];
        const Real into_owner = std::max(-flux, 0.0), into_neighbour = std::max(flux, 0.0);

        // Explicit face terms: higher-order convection, non-orthogonal and transpose diffusion,
        // added to the owner's source and subtracted from the neighbour's.
        Real explicit_owner[3];
        const Real* g_o = &grad_u_[9 * o];
        const Real* g_n = &grad_u_[9 * n];
        const Vec3& area = mesh_.face_area[f];
        const Vec3& k = mesh_.face_correction[f];
        {
            // Face gradient G_f = w G_O + (1 − w) G_N; (k·G_f)_j + (S·G_fᵀ)_j = Σ_i k_i G_ij + S_i
            // G_ji.
            double g[9];
            for (int m = 0; m < 9; ++m)
                g[m] = w * g_o[m] + (1 - w) * g_n[m];
            for (int j = 0; j < 3; ++j)
                explicit_owner[j] =
                    gamma * (k[0] * g[j] + k[1] * g[3 + j] + k[2] * g[6 + j] + area[0] * g[3 * j] +
                             area[1] * g[3 * j + 1] + area[2] * g[3 * j + 2]);
        }
        if (scheme != ConvectionScheme::upwind && flux != 0.0) {
            const bool from_owner = flux > 0.0;
            const std::size_t up = from_owner ? o : n;
            [[maybe_unused]] const std::size_t down = from_owner ? n : o;
            const Vec3 d = mesh_.centre[down] - mesh_.centre[up];
            const Vec3 to_face = mesh_.face_centre[f] - mesh_.centre[up];
            const Real* g_up = &grad_u_[9 * up];
            const Real lambda = from_owner ? 1 - w : w;
            for (int j = 0; j < 3; ++j) {
                const Real phi_c = u_old_[up][j];
                const Real phi_linear = w * u_old_[o][j] + (1 - w) * u_old_[n][j];
                const Real value = faceValue<scheme>(phi_c, u_old_[down][j], phi_linear, lambda,
                                                     componentGradient(g_up, j), d, to_face);
                explicit_owner[j] -= flux * (value - phi_c);
            }
        }
        if (o < n_owned_) {
            const Real diagonal = diffusion + into_owner;
            owner_diagonal += diagonal;
            off_[idx(mesh_.owner_slot[f])] = -diagonal;
            for (int j = 0; j < 3; ++j)
                owner_source[j] += explicit_owner[j];
        }
        if (n < n_owned_) {
            const Real diagonal = diffusion + into_neighbour;
            diag_[0][n] += diagonal;
            off_[idx(mesh_.neighbour_slot[f])] = -diagonal;
            source_[n] -= Vec3(explicit_owner[0], explicit_owner[1], explicit_owner[2]);
        }
    }
    flush();
}

void FluidSolver::assembleMomentum() {
    const Real inv_dt = 1.0 / settings_.dt;
    const Real inv_rho = 1.0 / settings_.density;
    for (std::size_t c = 0; c < n_owned_; ++c) {
        const Real volume = mesh_.volume[c];
        const Real time = eps_old_[c] * volume * inv_dt;
        const Real drag = drag_[c] * volume * inv_rho;
        diag_[0][c] = time + drag; // the other components share it but for the slip wall
        source_[c] = time * u_old_[c] + drag * particle_velocity_[c] +
                     (volume * inv_rho) * explicit_force_[c];
    }
    // Every off-diagonal slot belongs to one face, which writes it. The face loop is compiled per
    // scheme, so that the linear and upwind loops carry no limiter or gradient work.
    switch (settings_.convection) {
    case ConvectionScheme::upwind:
        assembleMomentumFaces<ConvectionScheme::upwind>();
        break;
    case ConvectionScheme::linear:
        assembleMomentumFaces<ConvectionScheme::linear>();
        break;
    case ConvectionScheme::linear_upwind:
        assembleMomentumFaces<ConvectionScheme::linear_upwind>();
        break;
    case ConvectionScheme::limited_linear:
        assembleMomentumFaces<ConvectionScheme::limited_linear>();
        break;
    }

    // Boundaries.
    {
        const fields::BoundaryFaces& in = mesh_.patch[inlet];
        for (std::size_t i = 0; i < in.size(); ++i) {
            const auto o = idx(in.owner[i]);
            const Vec3 u_b = inlet_superficial_[i] / eps_[o];
            const Real coefficient = -boundary_flux_[inlet][i] + nu_ * eps_[o] * in.delta[i];
            diag_[0][o] += coefficient;
            source_[o] += coefficient * u_b;
        }
    }
    {
        const fields::BoundaryFaces& faces = mesh_.patch[wall];
        for (std::size_t i = 0; i < faces.size(); ++i) {
            const auto o = idx(faces.owner[i]);
            const Real coefficient = nu_ * eps_[o] * faces.delta[i];
            if (!settings_.slip_wall)
                diag_[0][o] += coefficient;
        }
    }
    // Up to here every component has the same diagonal; only the slip wall tells them apart.
    if (settings_.slip_wall) {
        diag_[1] = diag_[0];
        diag_[2] = diag_[0];
        const fields::BoundaryFaces& faces = mesh_.patch[wall];
        for (std::size_t i = 0; i < faces.size(); ++i) {
            const auto o = idx(faces.owner[i]);
            const Real coefficient = nu_ * eps_[o] * faces.delta[i];
            // Slip: only the normal component is pulled to 0; the coupling between components
            // is explicit.
            const Vec3 normal = faces.area[i].normalized();
            for (int j = 0; j < 3; ++j) {
                diag_[idx(j)][o] += coefficient * normal[j] * normal[j];
                const Real others = u_old_[o].dot(normal) - normal[j] * u_old_[o][j];
                source_[o][j] -= coefficient * normal[j] * others;
            }
        }
    }
    const Real *d0 = diagonal(0), *d1 = diagonal(1), *d2 = diagonal(2);
    for (std::size_t c = 0; c < n_owned_; ++c)
        diag_mean_[c] = (d0[c] + d1[c] + d2[c]) / 3.0;
}

void FluidSolver::momentumFault(int component) const {
    // Where it started: the first owned cell with a non-finite input (force, drag, ε, source),
    // else the first with a non-finite velocity.
    std::ostringstream message;
    message << "fluid: non-finite velocity component " << component
            << " in the momentum solve at step " << step_ + 1;
    const auto where = [&](std::size_t c) {
        const Vec3& x = mesh_.centre[c];
        message << " in cell " << mesh_.cell_global[c] << " at (" << x.x() << ", " << x.y() << ", "
                << x.z() << ") m on rank " << mesh_.comm().rank() << " (explicit force "
                << explicit_force_[c].transpose() << " N/m³, K " << drag_[c] << ", ε " << eps_[c]
                << ", u_p " << particle_velocity_[c].transpose() << ")";
    };
    for (std::size_t c = 0; c < n_owned_; ++c)
        if (!source_[c].allFinite() || !std::isfinite(diag_mean_[c])) {
            message << ": a non-finite momentum source";
            where(c);
            throw Fault(message.str());
        }
    for (std::size_t c = 0; c < n_owned_; ++c)
        if (!u_[c].allFinite()) {
            message << ": the inputs on this rank are finite; the velocity is first non-finite";
            where(c);
            throw Fault(message.str());
        }
    message << " (the first bad cell is on another rank)";
    throw Fault(message.str());
}

void FluidSolver::solveMomentum(StepReport& report) {
    if (settings_.momentum_solver == MomentumSolver::petsc)
        solveMomentumPetsc(report);
    else
        solveMomentumGaussSeidel(report);
}

void FluidSolver::solveMomentumGaussSeidel(StepReport& report) {
    // rhs = source − εV∇p; the three components share the sweeps (and the halo exchanges)
    // but are separate scalar systems with their own convergence.
    std::vector<Vec3>& rhs = momentum_rhs_;
    rhs.resize(n_owned_);
    for (std::size_t c = 0; c < n_owned_; ++c)
        rhs[c] = source_[c] - eps_[c] * mesh_.volume[c] * grad_p_[c];

    // OpenFOAM's normalised residual per component, in its norm (sums of magnitudes):
    // |b − Ax|₁ / (|Ax − A x̄|₁ + |b − A x̄|₁ + 1e-20).
    const Real *d0 = diagonal(0), *d1 = diagonal(1), *d2 = diagonal(2);
    const auto residuals = [&](std::array<Real, 3>& normalised, std::array<Real, 3>& raw,
                               std::array<Real, 3>& factor, bool compute_factor) {
        std::array<double, 9> sums{};
        std::array<double, 3> mean{0, 0, 0};
        if (compute_factor) {
            std::array<double, 4> total{0, 0, 0, static_cast<double>(n_owned_)};
            for (std::size_t c = 0; c < n_owned_; ++c)
                for (int j = 0; j < 3; ++j)
                    total[idx(j)] += u_[c][j];
            mesh_.comm().sumInPlace(total);
            for (int j = 0; j < 3; ++j)
                mean[idx(j)] = total[idx(j)] / std::max(total[3], 1.0);
        }
        for (std::size_t c = 0; c < n_owned_; ++c) {
            Vec3 product(d0[c] * u_[c][0], d1[c] * u_[c][1], d2[c] * u_[c][2]);
            Vec3 row_sum(d0[c], d1[c], d2[c]);
            for (auto k = mesh_.row_start[c]; k < mesh_.row_start[c + 1]; ++k) {
                product += off_[idx(k)] * u_[idx(mesh_.column[idx(k)])];
                row_sum += Vec3::Constant(off_[idx(k)]);
            }
            for (int j = 0; j < 3; ++j) {
                sums[idx(j)] += std::abs(rhs[c][j] - product[j]);
                if (compute_factor) {
                    const double reference = mean[idx(j)] * row_sum[j];
                    sums[idx(3 + j)] += std::abs(product[j] - reference);
                    sums[idx(6 + j)] += std::abs(rhs[c][j] - reference);
                }
            }
        }
        mesh_.comm().sumInPlace(sums);
        for (int j = 0; j < 3; ++j) {
            raw[idx(j)] = sums[idx(j)];
            if (compute_factor)
                factor[idx(j)] = sums[idx(3 + j)] + sums[idx(6 + j)] + 1e-20;
            normalised[idx(j)] = raw[idx(j)] / factor[idx(j)];
        }
    };

    std::array<Real, 3> normalised{}, raw{}, factor{}, initial{};
    residuals(normalised, raw, factor, true);
    initial = raw;
    report.momentum_initial_residual = normalised;
    std::array<bool, 3> done{};
    const auto converged = [&](int j) {
        return normalised[idx(j)] <= settings_.momentum_absolute_tolerance ||
               raw[idx(j)] <= settings_.momentum_relative_tolerance * initial[idx(j)];
    };
    for (int j = 0; j < 3; ++j)
        done[idx(j)] = converged(j);
    int sweeps = 0;
    // 1/a_P per component; without the slip wall the three diagonals are one.
    const int distinct_diagonals = settings_.slip_wall ? 3 : 1;
    if (!(done[0] && done[1] && done[2]))
        for (int j = 0; j < distinct_diagonals; ++j) {
            inverse_diag_[idx(j)].resize(n_owned_);
            for (std::size_t c = 0; c < n_owned_; ++c)
                inverse_diag_[idx(j)][c] = 1 / diagonal(j)[c];
        }
    const Real* inverse[3] = {inverse_diag_[0].data(),
                              inverse_diag_[distinct_diagonals > 1 ? 1 : 0].data(),
                              inverse_diag_[distinct_diagonals > 1 ? 2 : 0].data()};
    while (!(done[0] && done[1] && done[2]) && sweeps < settings_.momentum_max_iterations) {
        // The cell relaxed just before this one is summed last: its value was stored a moment
        // ago, and every term summed after it would wait for that store. The sums are plain
        // scalars, which stay in registers.
        const auto relax = [&](std::size_t c, std::int32_t latest) {
            Real s0 = rhs[c][0], s1 = rhs[c][1], s2 = rhs[c][2];
            const auto term = [&](std::int32_t k) {
                const Real a = off_[idx(k)];
                const Vec3& v = u_[idx(mesh_.column[idx(k)])];
                s0 -= a * v[0];
                s1 -= a * v[1];
                s2 -= a * v[2];
            };
            const std::int32_t end = mesh_.row_start[c + 1];
            for (auto k = mesh_.row_start[c]; k < latest; ++k)
                term(k);
            for (auto k = latest + 1; k < end; ++k)
                term(k);
            if (latest < end)
                term(latest);
            Vec3& value = u_[c];
            if (!done[0])
                value[0] = s0 * inverse[0][c];
            if (!done[1])
                value[1] = s1 * inverse[1][c];
            if (!done[2])
                value[2] = s2 * inverse[2][c];
        };
        for (std::size_t c = 0; c < n_owned_; ++c)
            relax(c, forward_latest_[c]);
        for (std::size_t c = n_owned_; c-- > 0;)
            relax(c, backward_latest_[c]);
        fields::exchange(mesh_, u_);
        ++sweeps;
        for (int j = 0; j < 3; ++j)
            if (!done[idx(j)])
                report.momentum_iterations[idx(j)] = sweeps;
        residuals(normalised, raw, factor, false);
        for (int j = 0; j < 3; ++j) {
            if (!std::isfinite(raw[idx(j)]))
                momentumFault(j);
            done[idx(j)] = done[idx(j)] || converged(j);
        }
    }
    report.momentum_final_residual = normalised;
    fields::exchange(mesh_, u_);
}

void FluidSolver::solveMomentumPetsc(StepReport& report) {
    std::vector<double> values(pattern_columns_.size(), 0.0), rhs(n_owned_), x(n_owned_);
    for (int j = 0; j < 3; ++j) {
        if (j == 0 || settings_.slip_wall) {
            std::fill(values.begin(), values.end(), 0.0);
            for (std::size_t c = 0; c < n_owned_; ++c) {
                values[idx(diag_value_[c])] = diagonal(j)[c];
                for (auto k = mesh_.row_start[c]; k < mesh_.row_start[c + 1]; ++k)
                    values[idx(slot_value_[idx(k)])] = off_[idx(k)];
            }
            momentum_solver_->setValues(values);
        }
        for (std::size_t c = 0; c < n_owned_; ++c) {
            rhs[c] = source_[c][j] - eps_[c] * mesh_.volume[c] * grad_p_[c][j];
            x[c] = u_[c][j];
        }
        linsolve::Tolerances tolerances;
        tolerances.absolute = settings_.momentum_absolute_tolerance;
        tolerances.relative = settings_.momentum_relative_tolerance;
        tolerances.max_iterations = settings_.momentum_max_iterations;
        const linsolve::SolveReport solve = momentum_solver_->solve(rhs, x, tolerances);
        if (!solve.converged && solve.reason.find("DIVERGED_ITS") == std::string::npos)
            throw Fault("fluid: momentum solve (" + momentum_solver_->describe() +
                        ") failed for component " + std::to_string(j) + " at step " +
                        std::to_string(step_ + 1) + ": " + solve.reason);
        report.momentum_iterations[idx(j)] = solve.iterations;
        report.momentum_initial_residual[idx(j)] = solve.initial_residual;
        report.momentum_final_residual[idx(j)] = solve.final_residual;
        for (std::size_t c = 0; c < n_owned_; ++c)
            u_[c][j] = x[c];
    }
    fields::exchange(mesh_, u_);
}

} // namespace tubebed::fluid
