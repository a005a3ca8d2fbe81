// The local mesh (fields) and the PETSc-backed sparse solver (linsolve) on their own.
#include "fluid_case.hpp"
#include "linsolve/sparse_solver.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace tubebed;

TEST(LocalMesh, CoversTheMeshOnce) {
    const parallel::Communicator comm;
    mesh::OGridSpec spec{0.0254, 0.1, 4, 4, 10};
    const mesh::Mesh mesh = mesh::buildOGrid(spec);
    const parallel::CsrGraph graph = fields::cellGraph(mesh);
    for (const bool metis : {false, true}) {
        const parallel::Partition partition =
            metis ? parallel::partitionMetis(graph, comm.size())
                  : parallel::partitionSlabs(mesh.numLayers(),
                                             static_cast<int>(mesh.cellsPerLayer()), comm.size());
        const auto plan = parallel::HaloPlan::build(comm, graph, partition, 1);
        const fields::LocalMesh local(mesh, partition, plan, comm);
        // Owned volumes add up to the mesh volume (exact to round-off).
        double volume = 0.0, total = 0.0;
        for (LocalIndex c = 0; c < local.numOwned(); ++c)
            volume += local.volume[static_cast<std::size_t>(c)];
        for (Real v : mesh.cellVolumes())
            total += v;
        EXPECT_NEAR(comm.sum(volume), total, 1e-12 * total);
        // Every owned hexahedron sees its six faces: internal ones here, boundary ones in a patch.
        std::vector<int> faces(static_cast<std::size_t>(local.numOwned()), 0);
        for (std::size_t f = 0; f < local.numFaces(); ++f) {
            if (local.face_owner[f] < local.numOwned())
                ++faces[static_cast<std::size_t>(local.face_owner[f])];
            if (local.face_neighbour[f] < local.numOwned())
                ++faces[static_cast<std::size_t>(local.face_neighbour[f])];
        }
        for (const auto& patch : local.patch)
            for (LocalIndex o : patch.owner)
                ++faces[static_cast<std::size_t>(o)];
        for (int count : faces)
            EXPECT_EQ(count, 6);
        // Rows: owned cells are this rank's contiguous block, halo rows are the owners' rows.
        for (LocalIndex c = 0; c < local.numOwned(); ++c)
            EXPECT_EQ(local.row_of[static_cast<std::size_t>(c)], local.first_row + c);
        std::vector<Real> rows(static_cast<std::size_t>(local.numLocal()));
        for (std::size_t c = 0; c < rows.size(); ++c)
            rows[c] = static_cast<Real>(local.row_of[c]);
        std::vector<Real> exchanged = rows;
        fields::exchange(local, exchanged);
        EXPECT_EQ(exchanged, rows); // the halo's rows, computed locally, match the owners'
        EXPECT_EQ(comm.sum(static_cast<std::int64_t>(local.numOwned())), mesh.numCells());
    }
}

// The rows [first, last) of this rank of the n × n 1-D Dirichlet Laplacian (2 on the diagonal,
// −1 beside it), in the solver's CSR form.
struct SplitLaplacian {
    std::int64_t n, first, last;
    std::vector<std::int32_t> start{0};
    std::vector<std::int64_t> columns;
    std::vector<double> values;

    SplitLaplacian(const parallel::Communicator& comm, std::int64_t size)
        : n(size), first(comm.rank() * size / comm.size()),
          last((comm.rank() + 1) * size / comm.size()) {
        for (std::int64_t i = first; i < last; ++i) {
            for (std::int64_t j = i - 1; j <= i + 1; ++j)
                if (j >= 0 && j < n) {
                    columns.push_back(j);
                    values.push_back(j == i ? 2.0 : -1.0);
                }
            start.push_back(static_cast<std::int32_t>(columns.size()));
        }
    }
};

// A 1-D Dirichlet Laplacian split over the ranks: the solver must find the exact solution,
// and a change of values must reach PETSc while the preconditioner is reused.
TEST(SparseSolver, SolvesAndFollowsValueUpdates) {
    const parallel::Communicator comm;
    SplitLaplacian laplacian(comm, 200);
    const std::int64_t n = laplacian.n, first = laplacian.first, last = laplacian.last;
    const auto& start = laplacian.start;
    const auto& columns = laplacian.columns;
    auto& values = laplacian.values;
    linsolve::SparseSolver solver(comm, first, n, start, columns, "test_");
    EXPECT_TRUE(solver.directFill());
    solver.setRebuildInterval(0); // never rebuild after the first set-up
    double total_scale = 1.0;
    const auto solveFor = [&](double scale) {
        total_scale *= scale;
        for (auto& v : values)
            v = v * scale;
        solver.setValues(values);
        std::vector<double> exact, rhs, x(static_cast<std::size_t>(last - first), 0.0);
        for (std::int64_t i = first; i < last; ++i)
            exact.push_back(std::sin(0.1 * static_cast<double>(i)));
        for (std::int64_t i = first; i < last; ++i) { // rhs = A x_exact, with the exact halo
            double sum = 0.0;
            for (std::int64_t j = i - 1; j <= i + 1; ++j)
                if (j >= 0 && j < n)
                    sum += (j == i ? 2.0 : -1.0) * std::sin(0.1 * static_cast<double>(j));
            rhs.push_back(total_scale * sum);
        }
        linsolve::Tolerances tolerances{1e-15, 1e-13, 1000};
        const linsolve::SolveReport report = solver.solve(rhs, x, tolerances);
        EXPECT_TRUE(report.converged) << report.reason;
        double error = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i)
            error = std::max(error, std::abs(x[i] - exact[i]));
        return comm.max(error);
    };
    // Cond(A) ≈ 1.6e4: 1e-13 relative leaves errors far below 1e-8.
    EXPECT_LT(solveFor(1.0), 1e-8);
    EXPECT_LT(solveFor(3.0), 1e-8); // values ×3 (rhs too): same solution only if PETSc saw them
}

// The tolerances act on OpenFOAM's normalised residual in its own norm (sums of magnitudes),
// |b − Ax|₁ / (|Ax₀ − A x̄₀|₁ + |b − A x̄₀|₁) with x₀ the initial guess, so that equal tolerances
// mean equal work with the peer. Recomputed here from the returned solution: the report must give
// it, and the solve must stop at the tolerance, not short of it (a 2-norm test stops where this
// residual is still up to √n times larger) nor far beyond it (at most one CG iteration's reduction
// below it).
TEST(SparseSolver, StopsOnTheNormalisedOneNormResidual) {
    const parallel::Communicator comm;
    const SplitLaplacian a(comm, 200);
    const std::int64_t n = a.n, first = a.first, last = a.last;
    linsolve::SparseSolver solver(comm, first, n, a.start, a.columns, "norm_test_");
    solver.setValues(a.values);
    const auto local = static_cast<std::size_t>(last - first);
    std::vector<double> rhs(local), x(local, 0.0);
    for (std::size_t r = 0; r < local; ++r) // a smooth load with a spike: both norms differ
        rhs[r] = 1.0 + (first + static_cast<std::int64_t>(r) == n / 3 ? 50.0 : 0.0);
    const double tolerance = 1e-6;
    const linsolve::SolveReport report = solver.solve(rhs, x, {tolerance, 0.0, 1000});
    ASSERT_TRUE(report.converged) << report.reason;
    ASSERT_GT(report.iterations, 1);

    std::vector<double> whole(static_cast<std::size_t>(n), 0.0), whole_rhs(whole);
    for (std::size_t r = 0; r < local; ++r) {
        whole[static_cast<std::size_t>(first) + r] = x[r];
        whole_rhs[static_cast<std::size_t>(first) + r] = rhs[r];
    }
    comm.sumInPlace(whole);
    comm.sumInPlace(whole_rhs);
    // The factor is fixed by the initial guess (as OpenFOAM's): x = 0, so it is |b|₁.
    double residual = 0.0, factor = 0.0;
    for (std::int64_t i = 0; i < n; ++i) {
        double product = 0.0;
        for (std::int64_t j = i - 1; j <= i + 1; ++j)
            if (j >= 0 && j < n)
                product += (j == i ? 2.0 : -1.0) * whole[static_cast<std::size_t>(j)];
        const double b = whole_rhs[static_cast<std::size_t>(i)];
        residual += std::abs(b - product);
        factor += std::abs(b);
    }
    const double normalised = residual / factor;
    // x reaches ~5e3 here, so each b − Ax cancels terms of 1e4 against b ~ 1: ~1e-12 absolute
    // per row, about 1e-6 of this residual's 1-norm.
    EXPECT_NEAR(report.final_residual, normalised, 1e-5 * normalised);
    EXPECT_LE(normalised, tolerance);
    // CG on this matrix reduces the residual by far less than 1000 per iteration.
    EXPECT_GT(normalised, 1e-3 * tolerance);
}
