#pragma once
// A distributed sparse linear system with a fixed pattern, solved by PETSc KSP. The pattern
// (this rank's rows, their global columns) is given once and preallocated exactly; afterwards
// setValues() only rewrites the values in place, and solve() runs the KSP from the caller's
// initial guess (warm start). Options come from PETSc's database under the solver's prefix
// (e.g. -pressure_ksp_type, -pressure_pc_type), over the defaults given here.
//
// Convergence is judged on the scale-free residual OpenFOAM uses, so that tolerances mean the
// same here and in the peer runs: |b − Ax| / (|Ax − A x̄| + |b − A x̄| + 1e-20), x̄ the mean of
// the initial guess, with 2-norms. The solve stops when that is below `absolute`, or the
// residual has fallen by `relative` from its initial value; a solve that starts converged
// does no iteration (and no preconditioner set-up).
//
// Preconditioner reuse: the preconditioner is rebuilt after `rebuild_interval` value updates
// (1: every update; 0: only on request), and otherwise reused while the pattern holds.

#include "core/types.hpp"
#include "parallel/communicator.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace tubebed::linsolve {

struct SolverDefaults {
    std::string ksp_type = "cg";
    std::string pc_type = "gamg";
    // GAMG's strength threshold (used when the preconditioner is GAMG). On the tube's
    // anisotropic cells (axial 4.5 mm, lateral 1–2.5 mm) it keeps the aggregates within layers,
    // which cuts the iterations per solve about threefold against the default 0. 0.1 against
    // 0.05: the same single-phase iterations and, over 1 s of case II's flow on 2 ranks, 16.5
    // instead of 20.8 V-cycles per step on 320 cells per layer, 12.6 instead of 18.1 on 80 and
    // 16.7 instead of 19.8 on 180; on 320 the count falls off a cliff above 0.12–0.15, where
    // connections within a layer start to drop (jobs/bench/README.md).
    double gamg_threshold = 0.1;
    // Options set under the solver's prefix unless the database already has them (so the
    // command line and the case file override them). For GAMG: one symmetric SOR sweep as the
    // level smoother instead of two Chebyshev iterations, which on tube-32k cut the V-cycles
    // per solve from 1.9 to 1.5 and the pressure time per step by about a third; and a direct
    // solve once a level has fewer than 2000 rows, which there replaces the densest levels
    // (about 260 nonzeros per row) and saved another fifth of the step. Plain (unsmoothed)
    // aggregation: more V-cycles per solve (3 instead of 2.2 on the first corrector of
    // tube-32k, 19 instead of 11 per step of a coupled bed) but sparser coarse levels, so each
    // cycle and above all each rebuild (about 50 instead of 450 ms) is cheaper; measured
    // 10–35 % less time per single-phase step and 7–23 % less CPU per coupled step.
    std::vector<std::pair<std::string, std::string>> options{{"mg_levels_ksp_type", "richardson"},
                                                             {"mg_levels_pc_type", "sor"},
                                                             {"mg_levels_ksp_max_it", "1"},
                                                             {"pc_gamg_coarse_eq_limit", "2000"},
                                                             {"pc_gamg_agg_nsmooths", "0"}};
};

struct Tolerances {
    Real absolute = 1e-6; // on the normalised residual
    Real relative = 0.0;  // reduction of the residual; 0 = none
    int max_iterations = 1000;
};

struct SolveReport {
    int iterations = 0;
    Real initial_residual = 0.0; // normalised
    Real final_residual = 0.0;   // normalised
    bool converged = true;
    bool preconditioner_rebuilt = false;
    std::string reason;
};

class SparseSolver {
public:
    // row_start: numRows()+1 offsets into columns; columns: global column indices of each row
    // (the diagonal included), ascending within a row. Collective.
    SparseSolver(const parallel::Communicator& comm, std::int64_t first_row,
                 std::int64_t num_global_rows, std::span<const std::int32_t> row_start,
                 std::span<const std::int64_t> columns, const std::string& prefix,
                 const SolverDefaults& defaults = {});
    ~SparseSolver();
    SparseSolver(const SparseSolver&) = delete;
    SparseSolver& operator=(const SparseSolver&) = delete;

    std::size_t numRows() const { return row_start_.size() - 1; }
    std::size_t numValues() const { return columns_.size(); }

    // values: in the layout of `columns`. Collective.
    void setValues(std::span<const double> values);
    // x: the initial guess in, the solution out (this rank's rows). Collective. Does not throw
    // on divergence: the caller decides (report.converged, report.reason).
    SolveReport solve(std::span<const double> rhs, std::span<double> x,
                      const Tolerances& tolerances);

    // z = P⁻¹ r on this rank's rows, collective: a preconditioner of the caller's.
    using Preconditioner = std::function<void(std::span<const double> r, std::span<double> z)>;
    // Replaces PETSc's preconditioner with `apply` (a PCSHELL), unless the options database
    // names one under this solver's prefix (-<prefix>pc_type), which then stays. Returns
    // whether it took `apply`. The caller keeps what `apply` refers to alive and up to date
    // with the values set.
    bool setPreconditioner(Preconditioner apply);

    void setRebuildInterval(int interval) { rebuild_interval_ = interval; }
    void requestRebuild() { rebuild_requested_ = true; }
    // "cg/gamg" etc., from the KSP as configured.
    std::string describe() const;
    std::string prefix() const { return prefix_; }

    // Whether values go straight into PETSc's arrays (false: through MatSetValues).
    bool directFill() const;

private:
    void buildDirectFill(std::int64_t first_row);
    struct Impl;
    std::unique_ptr<Impl> impl_;
    parallel::Communicator comm_;
    std::string prefix_;
    std::vector<std::int32_t> row_start_;
    std::vector<std::int64_t> columns_;
    std::vector<double> row_sum_;
    int rebuild_interval_ = 1;
    int updates_since_rebuild_ = 0;
    bool rebuild_requested_ = false;
    bool set_up_ = false;
};

} // namespace tubebed::linsolve
