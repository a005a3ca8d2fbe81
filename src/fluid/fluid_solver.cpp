// Fluid solver set-up, the PISO pressure correctors, gradients and diagnostics. The momentum
// matrix and its solvers are in momentum.cpp.
#include "fluid/fluid_solver.hpp"

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "linsolve/petsc_session.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace tubebed::fluid {

namespace {
inline std::size_t idx(std::int64_t i) {
    return static_cast<std::size_t>(i);
}
constexpr int wall = static_cast<int>(mesh::Patch::wall);
constexpr int inlet = static_cast<int>(mesh::Patch::inlet);
constexpr int outlet = static_cast<int>(mesh::Patch::outlet);

// Adds faces' vectors to their owner cells, summing in registers while the owner repeats (the
// faces come sorted by owner) so that consecutive faces do not chain through one cell's store;
// finish() adds the last owner's sum.
class OwnerSums {
public:
    OwnerSums(std::vector<Vec3>& field, std::size_t owned)
        : field_(field), owned_(owned), current_(owned) {}
    void add(std::size_t owner, Real scale, const Vec3& v) {
        if (owner != current_) {
            finish();
            current_ = owner;
            s0_ = s1_ = s2_ = 0;
        }
        s0_ += scale * v[0];
        s1_ += scale * v[1];
        s2_ += scale * v[2];
    }
    void finish() {
        if (current_ < owned_)
            field_[current_] += Vec3(s0_, s1_, s2_);
        current_ = owned_;
    }

private:
    std::vector<Vec3>& field_;
    std::size_t owned_, current_;
    Real s0_ = 0, s1_ = 0, s2_ = 0;
};

// Internal face f's share of the Gauss gradient of φ: φ_f S_f to its owner, −φ_f S_f to an owned
// neighbour. One function for every such gradient, so that all sum alike to the bit.
inline void addGaussFace(const fields::LocalMesh& mesh, std::size_t f, std::size_t o, std::size_t n,
                         const std::vector<Real>& phi, OwnerSums& owner_sums,
                         std::vector<Vec3>& gradient, std::size_t owned) {
    const Real w = mesh.face_weight[f];
    const Real phi_f = w * phi[o] + (1 - w) * phi[n];
    const Vec3& area = mesh.face_area[f];
    owner_sums.add(o, phi_f, area);
    if (n < owned)
        gradient[n] -= phi_f * area;
}
} // namespace

int StepReport::pressureIterations() const {
    int total = 0;
    for (const auto& solve : pressure)
        total += solve.iterations;
    return total;
}

std::string StepReport::format() const {
    std::ostringstream line;
    line << "fluid step " << step << " t=" << std::setprecision(6) << time << " p-its";
    for (const auto& solve : pressure)
        line << ' ' << solve.iterations;
    line << std::setprecision(3) << " p-res0";
    for (const auto& solve : pressure)
        line << ' ' << solve.initial_residual;
    line << " p-res " << (pressure.empty() ? 0.0 : pressure.back().final_residual) << " U-its "
         << momentum_iterations[0] << '/' << momentum_iterations[1] << '/' << momentum_iterations[2]
         << " U-res "
         << std::max({momentum_final_residual[0], momentum_final_residual[1],
                      momentum_final_residual[2]})
         << " Co " << max_courant << " mass " << mass_imbalance << " (cell "
         << max_cell_mass_imbalance << ") " << std::setprecision(4) << seconds_total * 1e3 << " ms";
    return line.str();
}

FluidSolver::FluidSolver(const fields::LocalMesh& mesh, const FluidSettings& settings)
    : mesh_(mesh), settings_(settings),
      piso_(settings.n_correctors, settings.n_non_orth_correctors) {
    settings_.validate();
    linsolve::initialize();
    linsolve::insertOptions(settings_.pressure_options);
    nu_ = settings_.viscosity / settings_.density;
    n_owned_ = idx(mesh.numOwned());
    n_local_ = idx(mesh.numLocal());

    u_.assign(n_local_, Vec3::Zero());
    u_old_ = u_;
    p_.assign(n_local_, 0.0);
    eps_.assign(n_local_, 1.0);
    eps_old_ = eps_;
    drag_.assign(n_local_, 0.0);
    eps_rate_.assign(n_local_, 0.0);
    particle_velocity_.assign(n_local_, Vec3::Zero());
    explicit_force_.assign(n_local_, Vec3::Zero());
    grad_p_.assign(n_local_, Vec3::Zero());
    grad_u_.assign(9 * n_local_, 0.0);
    inverse_volume_.resize(n_owned_);
    for (std::size_t c = 0; c < n_owned_; ++c)
        inverse_volume_[c] = 1 / mesh.volume[c];
    rD_.assign(n_local_, 0.0);
    eps_rD_.assign(n_local_, 0.0);
    hbya_.assign(n_local_, Vec3::Zero());
    eps_hbya_.assign(n_local_, Vec3::Zero());
    cell_imbalance_.assign(n_owned_, 0.0);

    const std::size_t faces = mesh.numFaces();
    flux_.assign(faces, 0.0);
    flux_star_.assign(faces, 0.0);
    nonorth_flux_.assign(faces, 0.0);
    pressure_coefficient_.assign(faces, 0.0);
    for (int p = 0; p < mesh::num_patches; ++p)
        boundary_flux_[idx(p)].assign(mesh.patch[idx(p)].size(), 0.0);
    outlet_coefficient_.assign(mesh.patch[outlet].size(), 0.0);
    outlet_flux_star_.assign(mesh.patch[outlet].size(), 0.0);

    // Outlet centroid from the replicated mesh (the same on every rank).
    const mesh::Mesh& global = mesh.mesh();
    const mesh::PatchRange outlet_range = global.patchRange(mesh::Patch::outlet);
    Real outlet_area = 0.0;
    for (GlobalId f = outlet_range.start; f < outlet_range.start + outlet_range.count; ++f) {
        const Real area = global.faceAreaVectors()[idx(f)].norm();
        outlet_area += area;
        outlet_centre_ += area * global.faceCentres()[idx(f)];
    }
    if (outlet_area > 0)
        outlet_centre_ /= outlet_area;
    computeInletProfile();

    for (auto& d : diag_)
        d.assign(n_owned_, 0.0);
    diag_mean_.assign(n_owned_, 0.0);
    off_.assign(mesh.column.size(), 0.0);
    source_.assign(n_owned_, Vec3::Zero());
    forward_latest_.assign(n_owned_, 0);
    backward_latest_.assign(n_owned_, 0);
    for (std::size_t r = 0; r < n_owned_; ++r) {
        const std::int32_t end = mesh.row_start[r + 1];
        std::int32_t below = end, above = end;
        for (auto k = mesh.row_start[r]; k < end; ++k) {
            const auto column = idx(mesh.column[idx(k)]);
            if (column < r && (below == end || column > idx(mesh.column[idx(below)])))
                below = k;
            if (column > r && column < n_owned_ &&
                (above == end || column < idx(mesh.column[idx(above)])))
                above = k;
        }
        forward_latest_[r] = below;
        backward_latest_[r] = above;
    }

    // Pressure pattern: each owned row's CSR columns with the diagonal merged in, by global row.
    pattern_start_.assign(n_owned_ + 1, 0);
    slot_value_.assign(mesh.column.size(), -1);
    diag_value_.assign(n_owned_, -1);
    for (std::size_t r = 0; r < n_owned_; ++r) {
        const std::int64_t own_row = mesh.row_of[r];
        bool diagonal_placed = false;
        for (auto k = mesh.row_start[r]; k < mesh.row_start[r + 1]; ++k) {
            const std::int64_t column = mesh.row_of[idx(mesh.column[idx(k)])];
            if (!diagonal_placed && column > own_row) {
                diag_value_[r] = static_cast<std::int32_t>(pattern_columns_.size());
                pattern_columns_.push_back(own_row);
                diagonal_placed = true;
            }
            slot_value_[idx(k)] = static_cast<std::int32_t>(pattern_columns_.size());
            pattern_columns_.push_back(column);
        }
        if (!diagonal_placed) {
            diag_value_[r] = static_cast<std::int32_t>(pattern_columns_.size());
            pattern_columns_.push_back(own_row);
        }
        pattern_start_[r + 1] = static_cast<std::int32_t>(pattern_columns_.size());
    }
    matrix_values_.assign(pattern_columns_.size(), 0.0);
    face_values_.resize(mesh.numFaces());
    for (std::size_t f = 0; f < mesh.numFaces(); ++f) {
        FaceValues& at = face_values_[f];
        if (idx(mesh.face_owner[f]) < n_owned_)
            at.owner_off = slot_value_[idx(mesh.owner_slot[f])];
        if (idx(mesh.face_neighbour[f]) < n_owned_) {
            at.neighbour_off = slot_value_[idx(mesh.neighbour_slot[f])];
            at.neighbour_diagonal = diag_value_[idx(mesh.face_neighbour[f])];
        }
    }
    rhs_.assign(n_owned_, 0.0);
    if (settings_.pressure_preconditioner != PressurePreconditioner::petsc) {
        extruded_ = std::make_unique<ExtrudedPreconditioner>(mesh);
        if (!extruded_->available()) {
            if (settings_.pressure_preconditioner == PressurePreconditioner::extruded)
                throw InputError("fluid.pressure_preconditioner = extruded does not apply here: " +
                                 extruded_->reason() + " (allowed: auto or petsc)");
            extruded_reason_ = extruded_->reason();
            extruded_.reset();
        }
    }
    resetPressureSolver();
    if (settings_.momentum_solver == MomentumSolver::petsc) {
        momentum_solver_ = std::make_unique<linsolve::SparseSolver>(
            mesh.comm(), mesh.first_row, mesh.num_global_rows, pattern_start_, pattern_columns_,
            "momentum_", linsolve::SolverDefaults{"bcgs", "bjacobi", 0.0, {}});
        momentum_solver_->setRebuildInterval(1);
    }
}

FluidSolver::~FluidSolver() = default;

std::string FluidSolver::pressureSolverName() const {
    return pressure_solver_->describe();
}

std::string FluidSolver::describePressureSolve() const {
    if (extruded_active_)
        return pressureSolverName() +
               ", the extruded preconditioner (exact inverse of the "
               "layer-averaged Laplacian, " +
               extruded_->describeModes() + ")";
    std::string text = pressureSolverName();
    if (settings_.pressure_preconditioner == PressurePreconditioner::petsc)
        text += " (fluid.pressure_preconditioner = petsc)";
    else if (!extruded_)
        text += " (the extruded preconditioner does not apply: " + extruded_reason_ + ")";
    else
        text += " (a -pressure_pc_type option chose it)";
    return text;
}

void FluidSolver::computeInletProfile() {
    // The profile from the replicated mesh, so that its normalisation needs no communication.
    const mesh::Mesh& global = mesh_.mesh();
    const mesh::PatchRange range = global.patchRange(mesh::Patch::inlet);
    const Real radius = global.wallRadius();
    const auto shape = [&](const Vec3& x) {
        if (settings_.inlet_profile == InletProfile::uniform)
            return 1.0;
        const Real r2 = (x.x() * x.x() + x.y() * x.y()) / (radius * radius);
        return std::max(0.0, 2.0 * (1.0 - r2));
    };
    Real area_total = 0.0, shape_total = 0.0;
    for (GlobalId f = range.start; f < range.start + range.count; ++f) {
        const Real area = global.faceAreaVectors()[idx(f)].norm();
        area_total += area;
        shape_total += area * shape(global.faceCentres()[idx(f)]);
    }
    inlet_area_ = area_total;
    const Real scale = shape_total > 0 ? area_total / shape_total : 0.0;
    const fields::BoundaryFaces& faces = mesh_.patch[inlet];
    inlet_superficial_.resize(faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i) {
        const Vec3 inward = -faces.area[i].normalized();
        inlet_superficial_[i] = settings_.inlet_velocity * scale * shape(faces.centre[i]) * inward;
        boundary_flux_[inlet][i] = inlet_superficial_[i].dot(faces.area[i]);
    }
}

void FluidSolver::setInitialVoidFraction(const fields::ScalarField& eps) {
    TUBEBED_ASSERT(eps.size() >= n_owned_);
    std::copy(eps.begin(), eps.begin() + static_cast<std::ptrdiff_t>(n_owned_), eps_.begin());
    fields::exchange(mesh_, eps_);
    eps_old_ = eps_;
    computeInletProfile();
    if (fluxes_initialised_)
        initialiseFluxes();
}

void FluidSolver::setInletVelocity(Real superficial_velocity) {
    if (!(superficial_velocity >= 0) || !std::isfinite(superficial_velocity))
        throw InternalError("fluid: the inlet velocity must be finite and ≥ 0");
    settings_.inlet_velocity = superficial_velocity;
    computeInletProfile();
}

void FluidSolver::setClock(Real time, long step) {
    time_ = time;
    step_ = step;
}

void FluidSolver::exportState(State& state) const {
    for (std::size_t c = 0; c < n_owned_; ++c) {
        const auto g = idx(mesh_.cell_global[c]);
        state.velocity[g] = u_[c];
        state.pressure[g] = p_[c];
        state.eps[g] = eps_[c];
    }
    // A face between two ranks is written by the rank owning its mesh owner cell only, so that
    // summing the ranks' arrays gives every value exactly once.
    for (std::size_t f = 0; f < mesh_.numFaces(); ++f)
        if (idx(mesh_.face_owner[f]) < n_owned_)
            state.face_flux[idx(mesh_.face_global[f])] = flux_[f];
    for (int p = 0; p < mesh::num_patches; ++p)
        for (std::size_t b = 0; b < mesh_.patch[idx(p)].size(); ++b)
            state.face_flux[idx(mesh_.patch[idx(p)].global[b])] = boundary_flux_[idx(p)][b];
    state.time = time_;
    state.step = step_;
    state.inlet_velocity = settings_.inlet_velocity;
}

void FluidSolver::resetPressureSolver() {
    // A new solver rather than a rebuilt preconditioner: PETSc's setup draws random vectors
    // (GAMG's eigenvalue estimates) from a stream that a long-lived solver has advanced.
    pressure_solver_ = std::make_unique<linsolve::SparseSolver>(
        mesh_.comm(), mesh_.first_row, mesh_.num_global_rows, pattern_start_, pattern_columns_,
        "pressure_", linsolve::SolverDefaults{"cg", "gamg"});
    pressure_solver_->setRebuildInterval(settings_.pressure_rebuild_interval);
    extruded_active_ = extruded_ && pressure_solver_->setPreconditioner(
                                        [this](std::span<const double> r, std::span<double> z) {
                                            extruded_->apply(r, z);
                                        });
}

void FluidSolver::importState(const State& state) {
    for (std::size_t c = 0; c < n_local_; ++c) {
        const auto g = idx(mesh_.cell_global[c]);
        u_[c] = state.velocity[g];
        p_[c] = state.pressure[g];
        eps_[c] = state.eps[g];
    }
    u_old_ = u_;
    eps_old_ = eps_;
    settings_.inlet_velocity = state.inlet_velocity;
    computeInletProfile();
    for (std::size_t f = 0; f < mesh_.numFaces(); ++f)
        flux_[f] = state.face_flux[idx(mesh_.face_global[f])];
    for (int p = 0; p < mesh::num_patches; ++p)
        for (std::size_t b = 0; b < mesh_.patch[idx(p)].size(); ++b)
            boundary_flux_[idx(p)][b] = state.face_flux[idx(mesh_.patch[idx(p)].global[b])];
    fluxes_initialised_ = true;
    pressure_gradient_current_ = false;
    time_ = state.time;
    step_ = state.step;
}

void FluidSolver::setVelocity(const fields::VectorField& velocity) {
    TUBEBED_ASSERT(velocity.size() >= n_owned_);
    std::copy(velocity.begin(), velocity.begin() + static_cast<std::ptrdiff_t>(n_owned_),
              u_.begin());
    fields::exchange(mesh_, u_);
    u_old_ = u_;
    initialiseFluxes();
}

void FluidSolver::initialiseFluxes() {
    fields::exchange(mesh_, eps_);
    fields::exchange(mesh_, u_);
    for (std::size_t f = 0; f < mesh_.numFaces(); ++f) {
        const auto o = idx(mesh_.face_owner[f]), n = idx(mesh_.face_neighbour[f]);
        const Real w = mesh_.face_weight[f];
        const Vec3 superficial = w * eps_[o] * u_[o] + (1 - w) * eps_[n] * u_[n];
        flux_[f] = superficial.dot(mesh_.face_area[f]);
    }
    const fields::BoundaryFaces& out = mesh_.patch[outlet];
    for (std::size_t i = 0; i < out.size(); ++i) {
        const auto o = idx(out.owner[i]);
        boundary_flux_[outlet][i] = eps_[o] * u_[o].dot(out.area[i]);
    }
    std::fill(boundary_flux_[wall].begin(), boundary_flux_[wall].end(), 0.0);
    fluxes_initialised_ = true;
}

fields::ScalarField FluidSolver::modifiedPressure() const {
    fields::ScalarField p(n_local_);
    for (std::size_t c = 0; c < n_local_; ++c)
        p[c] = settings_.density * p_[c];
    return p;
}

fields::ScalarField FluidSolver::staticPressure() const {
    fields::ScalarField p(n_local_);
    for (std::size_t c = 0; c < n_local_; ++c)
        p[c] =
            settings_.density * (p_[c] + settings_.gravity.dot(mesh_.centre[c] - outlet_centre_));
    return p;
}

void FluidSolver::scalarGradient(const fields::ScalarField& phi, std::vector<Vec3>& gradient,
                                 bool outlet_zero) {
    std::fill(gradient.begin(), gradient.begin() + static_cast<std::ptrdiff_t>(n_owned_),
              Vec3::Zero());
    // The same sums in the same order as the last corrector's (correctFluxFaces, through
    // addGaussFace), so that a gradient computed here after a restart is that corrector's.
    OwnerSums owner_sums(gradient, n_owned_);
    for (std::size_t f = 0; f < mesh_.numFaces(); ++f)
        addGaussFace(mesh_, f, idx(mesh_.face_owner[f]), idx(mesh_.face_neighbour[f]), phi,
                     owner_sums, gradient, n_owned_);
    owner_sums.finish();
    for (int p = 0; p < mesh::num_patches; ++p) {
        const fields::BoundaryFaces& faces = mesh_.patch[idx(p)];
        const bool zero = outlet_zero && p == outlet;
        for (std::size_t i = 0; i < faces.size(); ++i) {
            const auto o = idx(faces.owner[i]);
            if (!zero)
                gradient[o] += phi[o] * faces.area[i];
        }
    }
    for (std::size_t c = 0; c < n_owned_; ++c)
        gradient[c] *= inverse_volume_[c];
    mesh_.halo().exchange(std::span<Vec3>(gradient));
}

void FluidSolver::velocityGradient() {
    std::fill(grad_u_.begin(), grad_u_.begin() + static_cast<std::ptrdiff_t>(9 * n_owned_), 0.0);
    // The face's outer product S_f u_f once, added to the owner and taken from the neighbour.
    const auto outer = [](const Vec3& area, const Vec3& value) {
        std::array<Real, 9> product;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                product[idx(3 * i + j)] = area[i] * value[j];
        return product;
    };
    const auto add = [this](std::size_t cell, const std::array<Real, 9>& product) {
        Real* g = &grad_u_[9 * cell];
        for (std::size_t k = 0; k < 9; ++k)
            g[k] += product[k];
    };
    const auto subtract = [this](std::size_t cell, const std::array<Real, 9>& product) {
        Real* g = &grad_u_[9 * cell];
        for (std::size_t k = 0; k < 9; ++k)
            g[k] -= product[k];
    };
    // The faces come sorted by owner: its sums stay in registers while the owner repeats.
    std::size_t current = n_owned_;
    std::array<Real, 9> owner_sum{};
    for (std::size_t f = 0; f < mesh_.numFaces(); ++f) {
        const auto o = idx(mesh_.face_owner[f]), n = idx(mesh_.face_neighbour[f]);
        if (o != current) {
            if (current < n_owned_)
                add(current, owner_sum);
            current = o;
            owner_sum.fill(0.0);
        }
        const Real w = mesh_.face_weight[f];
        const std::array<Real, 9> product = outer(mesh_.face_area[f], w * u_[o] + (1 - w) * u_[n]);
        for (std::size_t k = 0; k < 9; ++k)
            owner_sum[k] += product[k];
        if (n < n_owned_)
            subtract(n, product);
    }
    if (current < n_owned_)
        add(current, owner_sum);
    for (int p = 0; p < mesh::num_patches; ++p) {
        const fields::BoundaryFaces& faces = mesh_.patch[idx(p)];
        for (std::size_t i = 0; i < faces.size(); ++i) {
            const auto o = idx(faces.owner[i]);
            Vec3 value = u_[o]; // outlet: zero gradient
            if (p == inlet)
                value = inlet_superficial_[i] / eps_[o];
            else if (p == wall) {
                if (settings_.slip_wall) {
                    const Vec3 normal = faces.area[i].normalized();
                    value = u_[o] - u_[o].dot(normal) * normal;
                } else
                    value = Vec3::Zero();
            }
            add(o, outer(faces.area[i], value));
        }
    }
    for (std::size_t c = 0; c < n_owned_; ++c)
        for (std::size_t k = 0; k < 9; ++k)
            grad_u_[9 * c + k] *= inverse_volume_[c];
    fields::exchange(mesh_, std::span<Real>(grad_u_), 9);
}

StepReport FluidSolver::step() {
    const double start = wallSeconds();
    StepReport report;
    report.step = step_ + 1;
    report.time = time_ + settings_.dt;
    fields::exchange(mesh_, eps_);
    if (!fluxes_initialised_)
        initialiseFluxes();
    // The inlet fixes ε u: with ε changing at the inlet, the interstitial inlet velocity does.
    u_old_ = u_;

    double t0 = wallSeconds();
    velocityGradient();
    // The last corrector leaves the gradient of the pressure it solved; only a state loaded
    // from outside needs it computed.
    if (!pressure_gradient_current_)
        scalarGradient(p_, grad_p_, true);
    assembleMomentum();
    solveMomentum(report);
    report.seconds_momentum = wallSeconds() - t0;

    pressureCorrectors(report);
    std::string problem = findNonFinite(report.step);
    const int bad_ranks = diagnostics(report, problem.empty() ? 0 : 1);
    if (bad_ranks > 0)
        throw Fault(problem.empty() ? "fluid: non-finite values on another rank at step " +
                                          std::to_string(report.step) + " (see its message)"
                                    : problem);

    eps_old_ = eps_;
    time_ = report.time;
    step_ = report.step;
    report.seconds_total = wallSeconds() - start;
    return report;
}

void FluidSolver::computeHbyA() {
    const Real *d0 = diagonal(0), *d1 = diagonal(1), *d2 = diagonal(2);
    // HbyA = (b − Σ_N a_N u_N + (ā − a_c) u_c) / ā, ā the mean of the component diagonals.
    for (std::size_t c = 0; c < n_owned_; ++c) {
        // Scalar sums (registers) rather than an Eigen vector, which GCC keeps on the stack.
        Real h0 = source_[c][0], h1 = source_[c][1], h2 = source_[c][2];
        for (auto k = mesh_.row_start[c]; k < mesh_.row_start[c + 1]; ++k) {
            const Real a = off_[idx(k)];
            const Vec3& v = u_[idx(mesh_.column[idx(k)])];
            h0 -= a * v[0];
            h1 -= a * v[1];
            h2 -= a * v[2];
        }
        const Real a = diag_mean_[c];
        const Real inverse = 1 / a;
        hbya_[c] =
            Vec3((h0 + (a - d0[c]) * u_[c][0]) * inverse, (h1 + (a - d1[c]) * u_[c][1]) * inverse,
                 (h2 + (a - d2[c]) * u_[c][2]) * inverse);
        eps_hbya_[c] = eps_[c] * hbya_[c];
    }
    fields::exchange(mesh_, hbya_);
    for (std::size_t c = n_owned_; c < n_local_; ++c)
        eps_hbya_[c] = eps_[c] * hbya_[c];
}

void FluidSolver::beginPressureMatrix() {
    for (std::size_t c = 0; c < n_owned_; ++c)
        rD_[c] = eps_[c] * mesh_.volume[c] / diag_mean_[c];
    fields::exchange(mesh_, rD_);
    for (std::size_t c = 0; c < n_local_; ++c)
        eps_rD_[c] = eps_[c] * rD_[c];
    // Every off-diagonal slot belongs to one face, which writes it (in the first corrector's
    // face loop); the diagonals accumulate.
    for (std::size_t r = 0; r < n_owned_; ++r)
        matrix_values_[idx(diag_value_[r])] = 0.0;
}

void FluidSolver::finishPressureMatrix() {
    const fields::BoundaryFaces& out = mesh_.patch[outlet];
    for (std::size_t i = 0; i < out.size(); ++i) {
        const auto o = idx(out.owner[i]);
        const Real coefficient = eps_rD_[o] * out.delta[i];
        outlet_coefficient_[i] = coefficient;
        matrix_values_[idx(diag_value_[o])] += coefficient;
    }
    pressure_solver_->setValues(matrix_values_);
    if (extruded_active_)
        extruded_->update(pressure_coefficient_, outlet_coefficient_);
}

template <bool new_flux_star, bool assemble>
void FluidSolver::pressureSourceFaces() {
    // Explicit parts of the face gradient, from the latest pressure: the non-orthogonal
    // remainder, and the difference between the (εD)-weighted mean of the cell gradients, which
    // HbyA carries to the face, and (εD)_f times their plain mean. Where εD jumps (a porous
    // plug) the latter makes the face gradients average the cell gradients as the momentum
    // balance does; where εD is smooth it vanishes. The right-hand side gathers
    // −Σ_f (F* − explicit) per owned cell. The first pass also interpolates F* = (ε HbyA)_f·S,
    // and the first of all writes the matrix's face coefficients, in the same loop.
    // The faces come sorted by owner: its sums stay in registers while the owner repeats.
    std::size_t current = n_owned_;
    Real owner_rhs = 0, owner_diagonal = 0;
    const auto flush = [&] {
        if (current >= n_owned_)
            return;
        rhs_[current] += owner_rhs;
        if constexpr (assemble)
            matrix_values_[idx(diag_value_[current])] += owner_diagonal;
    };
    for (std::size_t f = 0; f < mesh_.numFaces(); ++f) {
        const auto o = idx(mesh_.face_owner[f]), n = idx(mesh_.face_neighbour[f]);
        if (o != current) {
            flush();
            current = o;
            owner_rhs = owner_diagonal = 0;
        }
        const Real w = mesh_.face_weight[f];
        const Real owner_part = w * eps_rD_[o];
        const Real neighbour_part = (1 - w) * eps_rD_[n];
        const Real coefficient = owner_part + neighbour_part;
        const Vec3& g_o = grad_p_[o];
        const Vec3& g_n = grad_p_[n];
        const Vec3 gradient = w * g_o + (1 - w) * g_n;
        // (a g_O + b g_N) − (a + b)(w g_O + (1 − w) g_N) = (a (1 − w) − b w)(g_O − g_N), with a
        // and b the owner's and neighbour's parts.
        const Real jump = owner_part * (1 - w) - neighbour_part * w;
        const Vec3& area = mesh_.face_area[f];
        const Real explicit_part =
            coefficient * mesh_.face_correction[f].dot(gradient) + jump * (g_o - g_n).dot(area);
        nonorth_flux_[f] = explicit_part;
        if constexpr (new_flux_star)
            flux_star_[f] = (w * eps_hbya_[o] + (1 - w) * eps_hbya_[n]).dot(area);
        const Real explicit_flux = flux_star_[f] - explicit_part;
        if constexpr (assemble) {
            const Real matrix_coefficient = coefficient * mesh_.face_delta[f];
            pressure_coefficient_[f] = matrix_coefficient;
            owner_diagonal += matrix_coefficient;
            const FaceValues& at = face_values_[f];
            if (o < n_owned_)
                matrix_values_[idx(at.owner_off)] = -matrix_coefficient;
            if (n < n_owned_) {
                matrix_values_[idx(at.neighbour_diagonal)] += matrix_coefficient;
                matrix_values_[idx(at.neighbour_off)] = -matrix_coefficient;
            }
        }
        owner_rhs -= explicit_flux;
        if (n < n_owned_)
            rhs_[n] += explicit_flux;
    }
    flush();
}

template <bool last>
void FluidSolver::correctFluxFaces() {
    // Conservative fluxes from the pressure just solved and, in the same face loop, the Gauss
    // gradient of that pressure; the last corrector also sums each cell's mass balance and
    // Σ|φ| for the step's diagnostics.
    OwnerSums owner_sums(grad_p_, n_owned_);
    for (std::size_t f = 0; f < mesh_.numFaces(); ++f) {
        const auto o = idx(mesh_.face_owner[f]), n = idx(mesh_.face_neighbour[f]);
        const Real flux =
            flux_star_[f] - pressure_coefficient_[f] * (p_[n] - p_[o]) - nonorth_flux_[f];
        flux_[f] = flux;
        addGaussFace(mesh_, f, o, n, p_, owner_sums, grad_p_, n_owned_);
        if constexpr (last) {
            const Real magnitude = std::abs(flux);
            if (o < n_owned_) {
                cell_imbalance_[o] += flux;
                cell_outflow_[o] += magnitude;
            }
            if (n < n_owned_) {
                cell_imbalance_[n] -= flux;
                cell_outflow_[n] += magnitude;
            }
        }
    }
    owner_sums.finish();
}

void FluidSolver::pressureCorrectors(StepReport& report) {
    pressure_gradient_current_ = false;
    double t0 = wallSeconds();
    beginPressureMatrix();
    report.seconds_pressure_assembly += wallSeconds() - t0;
    const Real inv_dt = 1.0 / settings_.dt;
    const fields::BoundaryFaces& out = mesh_.patch[outlet];
    for (int corrector = 0; corrector < piso_.correctors(); ++corrector) {
        t0 = wallSeconds();
        computeHbyA();
        for (std::size_t i = 0; i < out.size(); ++i) {
            const auto o = idx(out.owner[i]);
            outlet_flux_star_[i] = eps_hbya_[o].dot(out.area[i]);
        }
        report.seconds_pressure_assembly += wallSeconds() - t0;
        for (int non_orth = 0; non_orth <= piso_.nonOrthCorrectors(); ++non_orth) {
            t0 = wallSeconds();
            for (std::size_t c = 0; c < n_owned_; ++c)
                rhs_[c] = -mesh_.volume[c] * voidFractionRateOf(c, inv_dt);
            if (non_orth > 0)
                pressureSourceFaces<false, false>();
            else if (corrector > 0)
                pressureSourceFaces<true, false>();
            else {
                pressureSourceFaces<true, true>();
                finishPressureMatrix();
            }
            const fields::BoundaryFaces& in = mesh_.patch[inlet];
            for (std::size_t i = 0; i < in.size(); ++i)
                rhs_[idx(in.owner[i])] -= boundary_flux_[inlet][i];
            for (std::size_t i = 0; i < out.size(); ++i)
                rhs_[idx(out.owner[i])] -= outlet_flux_star_[i];
            report.seconds_pressure_assembly += wallSeconds() - t0;

            t0 = wallSeconds();
            linsolve::Tolerances tolerances;
            tolerances.absolute = settings_.pressure_absolute_tolerance;
            tolerances.relative = piso_.finalSolve(corrector, non_orth)
                                      ? settings_.pressure_final_relative_tolerance
                                      : settings_.pressure_relative_tolerance;
            tolerances.max_iterations = settings_.pressure_max_iterations;
            const linsolve::SolveReport solve =
                pressure_solver_->solve(rhs_, std::span<double>(p_.data(), n_owned_), tolerances);
            report.pressure.push_back(solve);
            report.seconds_pressure_solve += wallSeconds() - t0;
            if (!solve.converged)
                pressureFault(solve, corrector, non_orth);
            t0 = wallSeconds();
            fields::exchange(mesh_, p_);
            if (!piso_.finalNonOrth(non_orth))
                scalarGradient(p_, grad_p_, true);
            report.seconds_correction += wallSeconds() - t0;
        }
        t0 = wallSeconds();
        std::fill(grad_p_.begin(), grad_p_.begin() + static_cast<std::ptrdiff_t>(n_owned_),
                  Vec3::Zero());
        if (corrector + 1 < piso_.correctors())
            correctFluxFaces<false>();
        else {
            cell_outflow_.assign(n_owned_, 0.0);
            for (std::size_t c = 0; c < n_owned_; ++c)
                cell_imbalance_[c] = mesh_.volume[c] * voidFractionRateOf(c, inv_dt);
            correctFluxFaces<true>();
        }
        for (std::size_t i = 0; i < out.size(); ++i) {
            const auto o = idx(out.owner[i]);
            boundary_flux_[outlet][i] = outlet_flux_star_[i] + outlet_coefficient_[i] * p_[o];
        }
        for (int patch : {inlet, wall}) { // zero gradient: p_b = p_P; the outlet has p_b = 0
            const fields::BoundaryFaces& faces = mesh_.patch[idx(patch)];
            for (std::size_t i = 0; i < faces.size(); ++i)
                grad_p_[idx(faces.owner[i])] += p_[idx(faces.owner[i])] * faces.area[i];
        }
        for (std::size_t c = 0; c < n_owned_; ++c)
            grad_p_[c] *= inverse_volume_[c];
        mesh_.halo().exchange(std::span<Vec3>(grad_p_));
        for (std::size_t c = 0; c < n_owned_; ++c)
            u_[c] = hbya_[c] - rD_[c] * grad_p_[c];
        fields::exchange(mesh_, u_);
        report.seconds_correction += wallSeconds() - t0;
    }
    pressure_gradient_current_ = true;
}

void FluidSolver::pressureFault(const linsolve::SolveReport& solve, int corrector,
                                int non_orth) const {
    // Where: the owned cell with the largest pressure-equation source.
    std::size_t worst = 0;
    for (std::size_t c = 1; c < n_owned_; ++c)
        if (!(std::abs(rhs_[c]) <= std::abs(rhs_[worst])))
            worst = c;
    std::ostringstream message;
    message << "fluid: pressure solve (" << pressure_solver_->describe() << ") failed at step "
            << step_ + 1 << ", corrector " << corrector + 1 << ", non-orthogonal iteration "
            << non_orth << ": " << solve.reason << " after " << solve.iterations
            << " iterations, normalised residual " << solve.initial_residual << " -> "
            << solve.final_residual;
    if (n_owned_ > 0) {
        const Vec3& x = mesh_.centre[worst];
        message << "; on rank " << mesh_.comm().rank() << " the largest source is in cell "
                << mesh_.cell_global[worst] << " at (" << x.x() << ", " << x.y() << ", " << x.z()
                << ") m, " << rhs_[worst] << " m³/s";
    }
    throw Fault(message.str());
}

int FluidSolver::diagnostics(StepReport& report, int bad_here) {
    // The internal faces' part of each cell's balance and of Σ|φ| (for the Courant number,
    // 0.5 Δt Σ|φ| / (ε V) with the cell's ε) was summed in the last corrector's face loop; the
    // boundary faces' is added here.
    std::vector<Real>& outflow = cell_outflow_;
    Real inflow = 0.0, inlet_pressure_area = 0.0;
    for (int p = 0; p < mesh::num_patches; ++p) {
        const fields::BoundaryFaces& faces = mesh_.patch[idx(p)];
        for (std::size_t i = 0; i < faces.size(); ++i) {
            const auto o = idx(faces.owner[i]);
            const Real flux = boundary_flux_[idx(p)][i];
            cell_imbalance_[o] += flux;
            outflow[o] += std::abs(flux);
            if (p == inlet) {
                inflow -= flux;
                inlet_pressure_area += settings_.density * p_[o] * faces.area[i].norm();
            }
        }
    }
    Real local_sum = 0.0, local_max = 0.0, courant = 0.0;
    for (std::size_t c = 0; c < n_owned_; ++c) {
        local_sum += cell_imbalance_[c];
        local_max = std::max(local_max, std::abs(cell_imbalance_[c]));
        courant = std::max(courant, 0.5 * outflow[c] * settings_.dt / (eps_[c] * mesh_.volume[c]));
    }
    // One reduction for everything: three sums, the bad-rank count, and each rank's two
    // maxima in its own slots (a max through a sum; the rank counts here are small).
    const auto ranks = static_cast<std::size_t>(mesh_.comm().size());
    const auto me = static_cast<std::size_t>(mesh_.comm().rank());
    std::vector<double>& buffer = reduction_buffer_;
    buffer.assign(4 + 2 * ranks, 0.0);
    buffer[0] = local_sum;
    buffer[1] = inflow;
    buffer[2] = inlet_pressure_area;
    buffer[3] = bad_here;
    buffer[4 + 2 * me] = local_max;
    buffer[5 + 2 * me] = courant;
    mesh_.comm().sumInPlace(buffer);
    Real global_max = 0.0, global_courant = 0.0;
    for (std::size_t r = 0; r < ranks; ++r) {
        global_max = std::max(global_max, buffer[4 + 2 * r]);
        global_courant = std::max(global_courant, buffer[5 + 2 * r]);
    }
    report.through_flow = buffer[1];
    const Real scale = std::abs(buffer[1]) > 0 ? std::abs(buffer[1]) : 1.0;
    report.mass_imbalance = buffer[0] / scale;
    report.max_cell_mass_imbalance = global_max / scale;
    report.max_courant = global_courant;
    report.inlet_pressure = inlet_area_ > 0 ? buffer[2] / inlet_area_ : 0.0;
    return static_cast<int>(std::lround(buffer[3]));
}

std::string FluidSolver::findNonFinite(long step) const {
    for (std::size_t c = 0; c < n_owned_; ++c) {
        const char* field = nullptr;
        if (!u_[c].allFinite())
            field = "velocity U";
        else if (!std::isfinite(p_[c]))
            field = "pressure p";
        if (!field)
            continue;
        const Vec3& x = mesh_.centre[c];
        std::ostringstream problem;
        problem << "fluid: non-finite " << field << " at step " << step << " in cell "
                << mesh_.cell_global[c] << " at (" << x.x() << ", " << x.y() << ", " << x.z()
                << ") m on rank " << mesh_.comm().rank() << " (ε " << eps_[c] << ", K " << drag_[c]
                << ")";
        return problem.str();
    }
    return "";
}

} // namespace tubebed::fluid
