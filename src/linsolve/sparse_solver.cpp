// PETSc Mat/Vec/KSP behind SparseSolver.
#include "linsolve/sparse_solver.hpp"

#include "core/error.hpp"
#include "linsolve/petsc_check.hpp"
#include "linsolve/petsc_session.hpp"

#include <array>
#include <cmath>
#include <petscksp.h>

namespace tubebed::linsolve {

namespace {

// OpenFOAM's normalised residual, in its own norm (sums of magnitudes):
//   |b − Ax|₁ / (|Ax₀ − A x̄₀|₁ + |b − A x̄₀|₁),  x₀ the initial guess, x̄₀ its mean.
// PETSc hands the test the residual's 2-norm, a lower bound of its 1-norm, so the 1-norm (one
// product with A) is built only once that bound, and the 2-norm scaled by the ratio of the two
// norms last seen, say the solve may have converged.
struct ConvergenceContext {
    double norm_factor = 1.0; // 1-norm
    double absolute = 0.0;
    double relative = 0.0;
    double initial = 0.0;    // 1-norm of the initial residual
    double last = 0.0;       // 1-norm of the last residual, or its 2-norm bound while far off
    double norm_ratio = 1.0; // 1-norm / 2-norm of the last residual whose 1-norm was built
    bool last_exact = true;
    Vec work = nullptr, residual = nullptr;
};

PetscErrorCode normalisedTest(KSP ksp, PetscInt iteration, PetscReal rnorm,
                              KSPConvergedReason* reason, void* data) {
    auto* context = static_cast<ConvergenceContext*>(data);
    *reason = KSP_CONVERGED_ITERATING;
    if (!std::isfinite(rnorm)) {
        *reason = KSP_DIVERGED_NANORINF;
        return 0;
    }
    if (iteration == 0) {
        context->last = context->initial;
        context->last_exact = true;
        context->norm_ratio = rnorm > 0 ? context->initial / rnorm : 1.0;
        return 0;
    }
    const double absolute_limit = context->absolute * context->norm_factor;
    const double relative_limit = context->relative * context->initial;
    const double limit = std::max(absolute_limit, relative_limit);
    context->last = rnorm;
    context->last_exact = false;
    // The ratio of the norms moves by tens of percent between iterations (40–60 on the 32k
    // tube); a needless 1-norm costs one product with A, a missed stop a whole iteration.
    constexpr double ratio_margin = 3.0;
    if (rnorm <= limit && rnorm * context->norm_ratio <= ratio_margin * limit) {
        Vec residual = nullptr;
        PetscErrorCode error = KSPBuildResidual(ksp, context->work, context->residual, &residual);
        if (error)
            return error;
        PetscReal one_norm = 0;
        error = VecNorm(residual, NORM_1, &one_norm);
        if (error)
            return error;
        context->last = one_norm;
        context->last_exact = true;
        context->norm_ratio = rnorm > 0 ? one_norm / rnorm : context->norm_ratio;
        if (one_norm <= absolute_limit)
            *reason = KSP_CONVERGED_ATOL;
        else if (one_norm <= relative_limit)
            *reason = KSP_CONVERGED_RTOL;
    } else if (rnorm > 1e8 * context->initial) {
        *reason = KSP_DIVERGED_DTOL;
    }
    return 0;
}

PetscErrorCode applyShell(PC pc, Vec r, Vec z) {
    void* context = nullptr;
    PetscErrorCode error = PCShellGetContext(pc, &context);
    if (error)
        return error;
    const auto& apply = *static_cast<const SparseSolver::Preconditioner*>(context);
    PetscInt n = 0;
    error = VecGetLocalSize(r, &n);
    if (error)
        return error;
    const PetscScalar* in = nullptr;
    PetscScalar* out = nullptr;
    error = VecGetArrayRead(r, &in);
    if (error)
        return error;
    error = VecGetArray(z, &out);
    if (error)
        return error;
    const auto size = static_cast<std::size_t>(n);
    apply(std::span<const double>(in, size), std::span<double>(out, size));
    error = VecRestoreArray(z, &out);
    if (error)
        return error;
    return VecRestoreArrayRead(r, &in);
}

} // namespace

struct SparseSolver::Impl {
    SparseSolver::Preconditioner preconditioner;
    Mat matrix = nullptr;
    Vec rhs = nullptr;
    Vec solution = nullptr;
    KSP ksp = nullptr;
    std::vector<PetscInt> columns;
    ConvergenceContext context;
    // Direct fill: value k of the pattern goes to position target[k] of the diagonal block's
    // value array (target ≥ 0) or −1 − target[k] of the off-diagonal block's. Empty when the
    // stored structure could not be matched (then MatSetValues is used).
    std::vector<std::int64_t> target;
    bool identity_target = false; // target[k] = k and no off-diagonal block
    Mat diagonal_block = nullptr, off_block = nullptr;

    ~Impl() {
        if (!initialized())
            return;
        PetscBool finalized = PETSC_FALSE;
        PetscFinalized(&finalized);
        if (finalized)
            return;
        KSPDestroy(&ksp);
        VecDestroy(&context.work);
        VecDestroy(&context.residual);
        VecDestroy(&solution);
        VecDestroy(&rhs);
        MatDestroy(&matrix);
    }
};

SparseSolver::SparseSolver(const parallel::Communicator& comm, std::int64_t first_row,
                           std::int64_t num_global_rows, std::span<const std::int32_t> row_start,
                           std::span<const std::int64_t> columns, const std::string& prefix,
                           const SolverDefaults& defaults)
    : impl_(std::make_unique<Impl>()), comm_(comm), prefix_(prefix),
      row_start_(row_start.begin(), row_start.end()), columns_(columns.begin(), columns.end()) {
    initialize();
    TUBEBED_ASSERT(!row_start_.empty() &&
                   row_start_.back() == static_cast<std::int32_t>(columns_.size()));
    const auto rows = static_cast<PetscInt>(numRows());
    impl_->columns.assign(columns_.begin(), columns_.end());
    std::vector<PetscInt> diagonal_count(numRows(), 0), off_count(numRows(), 0);
    for (std::size_t r = 0; r < numRows(); ++r)
        for (auto k = row_start_[r]; k < row_start_[r + 1]; ++k) {
            const std::int64_t column = columns_[static_cast<std::size_t>(k)];
            if (column >= first_row && column < first_row + rows)
                ++diagonal_count[r];
            else
                ++off_count[r];
        }
    Mat& a = impl_->matrix;
    check(MatCreate(comm.raw(), &a), "MatCreate");
    check(MatSetSizes(a, rows, rows, static_cast<PetscInt>(num_global_rows),
                      static_cast<PetscInt>(num_global_rows)),
          "MatSetSizes");
    check(MatSetType(a, comm.size() > 1 ? MATMPIAIJ : MATSEQAIJ), "MatSetType");
    if (comm.size() > 1)
        check(MatMPIAIJSetPreallocation(a, 0, diagonal_count.data(), 0, off_count.data()),
              "MatMPIAIJSetPreallocation");
    else
        check(MatSeqAIJSetPreallocation(a, 0, diagonal_count.data()), "MatSeqAIJSetPreallocation");
    check(MatSetOption(a, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE), "MatSetOption");
    check(MatSetOption(a, MAT_NO_OFF_PROC_ENTRIES, PETSC_TRUE), "MatSetOption");
    // The pattern with unit diagonal, so the matrix is valid before the first setValues().
    std::vector<double> initial(columns_.size(), 0.0);
    for (std::size_t r = 0; r < numRows(); ++r)
        for (auto k = row_start_[r]; k < row_start_[r + 1]; ++k)
            if (columns_[static_cast<std::size_t>(k)] == first_row + static_cast<std::int64_t>(r))
                initial[static_cast<std::size_t>(k)] = 1.0;
    setValues(initial);
    check(MatSetOption(a, MAT_NEW_NONZERO_LOCATIONS, PETSC_FALSE), "MatSetOption");
    buildDirectFill(first_row);
    updates_since_rebuild_ = 0;

    check(MatCreateVecs(a, &impl_->solution, &impl_->rhs), "MatCreateVecs");
    check(VecDuplicate(impl_->rhs, &impl_->context.work), "VecDuplicate");
    check(VecDuplicate(impl_->rhs, &impl_->context.residual), "VecDuplicate");
    for (const auto& [name, value] : defaults.options) {
        const std::string option = "-" + prefix + name;
        PetscBool set = PETSC_FALSE;
        check(PetscOptionsHasName(nullptr, nullptr, option.c_str(), &set), "PetscOptionsHasName");
        if (!set)
            check(PetscOptionsSetValue(nullptr, option.c_str(), value.c_str()),
                  "PetscOptionsSetValue");
    }
    check(KSPCreate(comm.raw(), &impl_->ksp), "KSPCreate");
    KSP ksp = impl_->ksp;
    check(KSPSetOperators(ksp, a, a), "KSPSetOperators");
    check(KSPSetOptionsPrefix(ksp, prefix.c_str()), "KSPSetOptionsPrefix");
    check(KSPSetType(ksp, defaults.ksp_type.c_str()), "KSPSetType");
    PC pc = nullptr;
    check(KSPGetPC(ksp, &pc), "KSPGetPC");
    check(PCSetType(pc, defaults.pc_type.c_str()), "PCSetType");
    if (defaults.pc_type == "gamg") {
        PetscReal threshold = defaults.gamg_threshold;
        check(PCGAMGSetThreshold(pc, &threshold, 1), "PCGAMGSetThreshold");
    }
    check(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
    // solve() hands KSP the residual equation A e = b − A x₀, whose right-hand side it has
    // built anyway, so KSP starts from zero and needs no product of its own.
    check(KSPSetInitialGuessNonzero(ksp, PETSC_FALSE), "KSPSetInitialGuessNonzero");
    check(KSPSetFromOptions(ksp), "KSPSetFromOptions");
    check(KSPSetConvergenceTest(ksp, normalisedTest, &impl_->context, nullptr),
          "KSPSetConvergenceTest");
}

SparseSolver::~SparseSolver() = default;

// PETSc's AIJ blocks store each row's columns ascending, as the pattern is; checked here entry
// by entry against the assembled structure, so the values can be written straight into the
// blocks' arrays afterwards (no per-row MatSetValues, no assembly).
void SparseSolver::buildDirectFill(std::int64_t first_row) {
    Impl& impl = *impl_;
    impl.target.clear();
    Mat a = impl.matrix;
    const PetscInt* garray = nullptr;
    if (comm_.size() > 1)
        check(MatMPIAIJGetSeqAIJ(a, &impl.diagonal_block, &impl.off_block, &garray),
              "MatMPIAIJGetSeqAIJ");
    else
        impl.diagonal_block = a;
    const auto structure = [](Mat block, const PetscInt** ia, const PetscInt** ja, PetscInt* n) {
        PetscBool done = PETSC_FALSE;
        check(MatGetRowIJ(block, 0, PETSC_FALSE, PETSC_FALSE, n, ia, ja, &done), "MatGetRowIJ");
        return done == PETSC_TRUE;
    };
    const PetscInt *dia = nullptr, *dja = nullptr, *oia = nullptr, *oja = nullptr;
    PetscInt dn = 0, on = 0;
    bool ok = structure(impl.diagonal_block, &dia, &dja, &dn);
    if (impl.off_block)
        ok = structure(impl.off_block, &oia, &oja, &on) && ok;
    std::vector<std::int64_t> target(columns_.size());
    const auto rows = static_cast<std::int64_t>(numRows());
    for (std::size_t r = 0; ok && r < numRows(); ++r) {
        PetscInt d = dia[r], o = impl.off_block ? oia[r] : 0;
        for (auto k = row_start_[r]; ok && k < row_start_[r + 1]; ++k) {
            const std::int64_t column = columns_[static_cast<std::size_t>(k)];
            if (column >= first_row && column < first_row + rows) {
                ok = d < dia[r + 1] && dja[d] == column - first_row;
                target[static_cast<std::size_t>(k)] = d++;
            } else {
                ok = impl.off_block && o < oia[r + 1] && garray[oja[o]] == column;
                target[static_cast<std::size_t>(k)] = -1 - static_cast<std::int64_t>(o++);
            }
        }
        ok = ok && d == dia[r + 1] && (!impl.off_block || o == oia[r + 1]);
    }
    PetscBool done = PETSC_FALSE;
    check(MatRestoreRowIJ(impl.diagonal_block, 0, PETSC_FALSE, PETSC_FALSE, &dn, &dia, &dja, &done),
          "MatRestoreRowIJ");
    if (impl.off_block)
        check(MatRestoreRowIJ(impl.off_block, 0, PETSC_FALSE, PETSC_FALSE, &on, &oia, &oja, &done),
              "MatRestoreRowIJ");
    if (ok) {
        impl.identity_target = !impl.off_block;
        for (std::size_t k = 0; impl.identity_target && k < target.size(); ++k)
            impl.identity_target = target[k] == static_cast<std::int64_t>(k);
        impl.target = std::move(target);
    }
}

void SparseSolver::setValues(std::span<const double> values) {
    TUBEBED_ASSERT(values.size() == columns_.size());
    if (!impl_->target.empty()) {
        Impl& impl = *impl_;
        PetscScalar* diagonal = nullptr;
        PetscScalar* off = nullptr;
        check(MatSeqAIJGetArray(impl.diagonal_block, &diagonal), "MatSeqAIJGetArray");
        if (impl.off_block)
            check(MatSeqAIJGetArray(impl.off_block, &off), "MatSeqAIJGetArray");
        row_sum_.assign(numRows(), 0.0);
        if (impl.identity_target) { // one rank: PETSc stores the values in the pattern's order
            std::copy(values.begin(), values.end(), diagonal);
            for (std::size_t r = 0; r < numRows(); ++r) {
                double sum = 0.0;
                for (auto k = row_start_[r]; k < row_start_[r + 1]; ++k)
                    sum += values[static_cast<std::size_t>(k)];
                row_sum_[r] = sum;
            }
        }
        for (std::size_t r = 0; !impl.identity_target && r < numRows(); ++r) {
            double sum = 0.0;
            for (auto k = row_start_[r]; k < row_start_[r + 1]; ++k) {
                const auto i = static_cast<std::size_t>(k);
                const std::int64_t t = impl.target[i];
                if (t >= 0)
                    diagonal[t] = values[i];
                else
                    off[-1 - t] = values[i];
                sum += values[i];
            }
            row_sum_[r] = sum;
        }
        check(MatSeqAIJRestoreArray(impl.diagonal_block, &diagonal), "MatSeqAIJRestoreArray");
        if (impl.off_block) {
            check(MatSeqAIJRestoreArray(impl.off_block, &off), "MatSeqAIJRestoreArray");
            // The parent must see the change too, or KSP would think the operator unchanged:
            // an assembly with nothing stashed only bumps its state (and checks the blocks).
            check(MatAssemblyBegin(impl.matrix, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
            check(MatAssemblyEnd(impl.matrix, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
        }
        ++updates_since_rebuild_;
        return;
    }
    const PetscInt first = [&] {
        PetscInt lo = 0, hi = 0;
        check(MatGetOwnershipRange(impl_->matrix, &lo, &hi), "MatGetOwnershipRange");
        return lo;
    }();
    row_sum_.assign(numRows(), 0.0);
    for (std::size_t r = 0; r < numRows(); ++r) {
        const PetscInt row = first + static_cast<PetscInt>(r);
        const auto begin = row_start_[r];
        const auto count = static_cast<PetscInt>(row_start_[r + 1] - begin);
        check(MatSetValues(impl_->matrix, 1, &row, count, impl_->columns.data() + begin,
                           values.data() + begin, INSERT_VALUES),
              "MatSetValues");
        double sum = 0.0;
        for (auto k = begin; k < row_start_[r + 1]; ++k)
            sum += values[static_cast<std::size_t>(k)];
        row_sum_[r] = sum;
    }
    check(MatAssemblyBegin(impl_->matrix, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
    check(MatAssemblyEnd(impl_->matrix, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
    ++updates_since_rebuild_;
}

SolveReport SparseSolver::solve(std::span<const double> rhs, std::span<double> x,
                                const Tolerances& tolerances) {
    TUBEBED_ASSERT(rhs.size() == numRows() && x.size() == numRows());
    Impl& impl = *impl_;
    // x → PETSc, A x, then the normalisation factor from local sums and one reduction; the
    // residual b − A x becomes the right-hand side of the correction e that KSP solves for.
    PetscScalar* array = nullptr;
    check(VecGetArray(impl.solution, &array), "VecGetArray");
    std::copy(x.begin(), x.end(), array);
    check(VecRestoreArray(impl.solution, &array), "VecRestoreArray");
    check(MatMult(impl.matrix, impl.solution, impl.rhs), "MatMult"); // rhs holds A x for now
    const PetscScalar* product = nullptr;
    check(VecGetArrayRead(impl.rhs, &product), "VecGetArrayRead");
    std::array<double, 2> count_sum{static_cast<double>(numRows()), 0.0};
    for (double value : x)
        count_sum[1] += value;
    comm_.sumInPlace(count_sum);
    const double mean = count_sum[1] / std::max(count_sum[0], 1.0);
    std::array<double, 3> magnitudes{0.0, 0.0, 0.0};
    for (std::size_t r = 0; r < numRows(); ++r) {
        const double reference = mean * row_sum_[r];
        magnitudes[0] += std::abs(product[r] - reference);
        magnitudes[1] += std::abs(rhs[r] - reference);
        magnitudes[2] += std::abs(rhs[r] - product[r]);
    }
    check(VecRestoreArrayRead(impl.rhs, &product), "VecRestoreArrayRead");
    comm_.sumInPlace(magnitudes);
    ConvergenceContext& context = impl.context;
    context.norm_factor = magnitudes[0] + magnitudes[1] + 1e-20;
    context.absolute = tolerances.absolute;
    context.relative = tolerances.relative;
    context.initial = magnitudes[2];

    SolveReport report;
    report.initial_residual = context.initial / context.norm_factor;
    if (!std::isfinite(report.initial_residual)) {
        report.converged = false;
        report.reason = "non-finite right-hand side or initial guess";
        report.final_residual = report.initial_residual;
        return report;
    }
    if (report.initial_residual <= tolerances.absolute) {
        report.final_residual = report.initial_residual;
        report.reason = "converged before iterating";
        return report;
    }

    check(VecGetArray(impl.rhs, &array), "VecGetArray");
    for (std::size_t r = 0; r < numRows(); ++r)
        array[r] = rhs[r] - array[r];
    check(VecRestoreArray(impl.rhs, &array), "VecRestoreArray");
    const bool rebuild = !set_up_ || rebuild_requested_ ||
                         (rebuild_interval_ > 0 && updates_since_rebuild_ >= rebuild_interval_);
    check(KSPSetReusePreconditioner(impl.ksp, rebuild ? PETSC_FALSE : PETSC_TRUE),
          "KSPSetReusePreconditioner");
    check(KSPSetTolerances(impl.ksp, PETSC_DEFAULT, PETSC_DEFAULT, PETSC_DEFAULT,
                           static_cast<PetscInt>(tolerances.max_iterations)),
          "KSPSetTolerances");
    const PetscErrorCode error = KSPSolve(impl.ksp, impl.rhs, impl.solution);
    if (rebuild) {
        set_up_ = true;
        rebuild_requested_ = false;
        updates_since_rebuild_ = 0;
        report.preconditioner_rebuilt = true;
    }
    if (error) {
        report.converged = false;
        const char* text = nullptr;
        PetscErrorMessage(error, &text, nullptr);
        report.reason = std::string("KSPSolve failed: ") + (text ? text : "unknown error");
        return report;
    }
    PetscInt iterations = 0;
    check(KSPGetIterationNumber(impl.ksp, &iterations), "KSPGetIterationNumber");
    KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
    check(KSPGetConvergedReason(impl.ksp, &reason), "KSPGetConvergedReason");
    const char* reason_text = nullptr;
    check(KSPGetConvergedReasonString(impl.ksp, &reason_text), "KSPGetConvergedReasonString");
    report.iterations = static_cast<int>(iterations);
    if (!context.last_exact) { // stopped before the bound called for the 1-norm
        check(MatMult(impl.matrix, impl.solution, context.residual), "MatMult");
        check(VecAYPX(context.residual, -1.0, impl.rhs), "VecAYPX");
        PetscReal one_norm = 0;
        check(VecNorm(context.residual, NORM_1, &one_norm), "VecNorm");
        context.last = one_norm;
    }
    report.final_residual = context.last / context.norm_factor;
    report.converged = reason > 0;
    report.reason = reason_text ? reason_text : "";

    const PetscScalar* correction = nullptr;
    check(VecGetArrayRead(impl.solution, &correction), "VecGetArrayRead");
    for (std::size_t r = 0; r < numRows(); ++r)
        x[r] += correction[r];
    check(VecRestoreArrayRead(impl.solution, &correction), "VecRestoreArrayRead");
    return report;
}

bool SparseSolver::setPreconditioner(Preconditioner apply) {
    const std::string option = "-" + prefix_ + "pc_type";
    PetscBool named = PETSC_FALSE;
    check(PetscOptionsHasName(nullptr, nullptr, option.c_str(), &named), "PetscOptionsHasName");
    if (named)
        return false;
    impl_->preconditioner = std::move(apply);
    PC pc = nullptr;
    check(KSPGetPC(impl_->ksp, &pc), "KSPGetPC");
    check(PCSetType(pc, PCSHELL), "PCSetType");
    check(PCShellSetContext(pc, &impl_->preconditioner), "PCShellSetContext");
    check(PCShellSetApply(pc, applyShell), "PCShellSetApply");
    set_up_ = false;
    return true;
}

bool SparseSolver::directFill() const {
    return !impl_->target.empty();
}

std::string SparseSolver::describe() const {
    KSPType ksp_type = nullptr;
    check(KSPGetType(impl_->ksp, &ksp_type), "KSPGetType");
    PC pc = nullptr;
    check(KSPGetPC(impl_->ksp, &pc), "KSPGetPC");
    PCType pc_type = nullptr;
    check(PCGetType(pc, &pc_type), "PCGetType");
    return std::string(ksp_type ? ksp_type : "?") + "/" + (pc_type ? pc_type : "?");
}

} // namespace tubebed::linsolve
