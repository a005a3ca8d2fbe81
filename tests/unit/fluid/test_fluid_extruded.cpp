// The extruded pressure preconditioner (src/fluid/extruded_preconditioner.hpp): the exact
// inverse of a Laplacian whose face coefficients are constant per layer, the same on any slab
// partition; refused where it does not apply; and in the fluid solver the same solution as
// GAMG in fewer iterations.
#include "core/error.hpp"
#include "fluid_case.hpp"

#include <gtest/gtest.h>
#include <random>

using namespace tubebed;

namespace {

mesh::OGridSpec smallTube() {
    mesh::OGridSpec spec;
    spec.diameter = 0.0254;
    spec.length = 0.1;
    spec.core_cells = 4;
    spec.radial_cells = 3;
    spec.axial_layers = 16;
    return spec;
}

// y = A x on the owned cells for face coefficients a_f (per local face) and outlet
// coefficients (Dirichlet p = 0 beyond the outlet), x given on the local cells.
std::vector<Real> product(const fields::LocalMesh& local, std::span<const Real> face,
                          std::span<const Real> outlet, const std::vector<Real>& x) {
    std::vector<Real> y(static_cast<std::size_t>(local.numOwned()), 0.0);
    for (std::size_t f = 0; f < local.numFaces(); ++f) {
        const auto o = static_cast<std::size_t>(local.face_owner[f]);
        const auto n = static_cast<std::size_t>(local.face_neighbour[f]);
        const Real flux = face[f] * (x[o] - x[n]);
        if (o < y.size())
            y[o] += flux;
        if (n < y.size())
            y[n] -= flux;
    }
    const fields::BoundaryFaces& out = local.boundary(mesh::Patch::outlet);
    for (std::size_t i = 0; i < out.size(); ++i)
        y[static_cast<std::size_t>(out.owner[i])] +=
            outlet[i] * x[static_cast<std::size_t>(out.owner[i])];
    return y;
}

// Face coefficients g_f times a factor per layer (lateral) and per layer pair (axial), or
// times a factor that also varies within a layer.
void coefficients(const fluidcase::FluidCase& c, bool within_layer, std::vector<Real>& face,
                  std::vector<Real>& outlet) {
    const fields::LocalMesh& local = *c.local;
    face.resize(local.numFaces());
    for (std::size_t f = 0; f < local.numFaces(); ++f) {
        const GlobalId o = local.cell_global[static_cast<std::size_t>(local.face_owner[f])];
        const GlobalId n = local.cell_global[static_cast<std::size_t>(local.face_neighbour[f])];
        const int lo = c.mesh->layerOf(o), ln = c.mesh->layerOf(n);
        Real factor = lo == ln ? 1.0 + 0.5 * std::sin(0.7 * lo) : 2.0 + std::cos(0.3 * (lo + ln));
        if (within_layer)
            factor *= 1.0 + 0.4 * std::sin(static_cast<Real>(o % c.mesh->cellsPerLayer()));
        face[f] = factor * local.face_delta[f];
    }
    const fields::BoundaryFaces& out = local.boundary(mesh::Patch::outlet);
    outlet.resize(out.size());
    for (std::size_t i = 0; i < out.size(); ++i)
        outlet[i] = 0.8 * out.delta[i];
}

// max |apply(A x) − x| / max |x| over the ranks, x random (the same global field on any
// partition).
Real inverseError(const fluidcase::FluidCase& c, bool within_layer, bool use_symmetry = true,
                  bool single_precision = false) {
    const fields::LocalMesh& local = *c.local;
    fluid::ExtrudedPreconditioner preconditioner(local, use_symmetry, single_precision);
    EXPECT_TRUE(preconditioner.available()) << preconditioner.reason();
    if (!preconditioner.available())
        return 1.0;
    std::vector<Real> face, outlet;
    coefficients(c, within_layer, face, outlet);
    preconditioner.update(face, outlet);
    std::vector<Real> x(static_cast<std::size_t>(local.numLocal()));
    for (std::size_t i = 0; i < x.size(); ++i) {
        std::mt19937_64 random(static_cast<std::uint64_t>(local.cell_global[i]) + 1);
        x[i] = std::uniform_real_distribution<Real>(-1.0, 1.0)(random);
    }
    const std::vector<Real> y = product(local, face, outlet, x);
    std::vector<Real> z(y.size());
    preconditioner.apply(y, z);
    Real error = 0, scale = 0;
    for (std::size_t i = 0; i < z.size(); ++i) {
        error = std::max(error, std::abs(z[i] - x[i]));
        scale = std::max(scale, std::abs(x[i]));
    }
    return local.comm().max(error) / local.comm().max(scale);
}

} // namespace

// With coefficients constant per layer the preconditioner is A's exact inverse: 1e-9 leaves
// room for the round-off of a dense eigendecomposition and two products (about 1e-13 here) and
// is far below the O(1) error a wrong mode, sign or gathered layer gives (checked by the
// coefficients that vary within a layer, which it cannot invert exactly).
TEST(ExtrudedPreconditioner, InvertsTheLayerAveragedLaplacianOnSlabs) {
    const parallel::Communicator comm;
    fluid::FluidSettings settings;
    settings.pressure_preconditioner = fluid::PressurePreconditioner::petsc;
    const fluidcase::FluidCase c(smallTube(), settings, comm, fluidcase::Partitioner::slabs);
    EXPECT_LT(inverseError(c, false), 1e-9);
    EXPECT_GT(inverseError(c, true), 1e-3);
    EXPECT_LT(inverseError(c, false, false), 1e-9);
}

// The solver's products in single precision: each is float's unit round-off (6e-8) times the
// terms of a product and the modes' scalings, measured at 3e-6 (split) and 1.4e-6 (dense) here.
// 1e-4 leaves 30 times that and is still 10 times below the 1e-3 that coefficients varying
// within a layer are asserted to give above, which no rounding can. The solves' accuracy is
// CG's residual test, in double: GivesGamgsSolutionInFewerIterations converges to 1e-12 on it.
TEST(ExtrudedPreconditioner, InvertsToSinglePrecisionInTheSolver) {
    const parallel::Communicator comm;
    fluid::FluidSettings settings;
    settings.pressure_preconditioner = fluid::PressurePreconditioner::petsc;
    const fluidcase::FluidCase c(smallTube(), settings, comm, fluidcase::Partitioner::slabs);
    for (const bool use_symmetry : {true, false}) {
        const Real error = inverseError(c, false, use_symmetry, true);
        EXPECT_LT(error, 1e-4) << (use_symmetry ? "split" : "dense");
        EXPECT_GT(error, 1e-9) << "single precision was not used";
        if (comm.rank() == 0)
            std::printf("single-precision inverse error (%s): %.2e\n",
                        use_symmetry ? "split" : "dense", error);
    }
}

// The O-grid's quarter-turn symmetry splits the cross-section into blocks of n/4, n/4 and n/2
// (its 16 core cells and 3 × 16 ring cells form 16 orbits of four); the split operator is the
// dense one in other coordinates, so both give the same z to round-off (1e-12 of max |z|, the
// products' error being about 1e-15) for coefficients that vary within a layer too.
TEST(ExtrudedPreconditioner, SplitsTheOGridByItsQuarterTurn) {
    const parallel::Communicator comm;
    fluid::FluidSettings settings;
    settings.pressure_preconditioner = fluid::PressurePreconditioner::petsc;
    const fluidcase::FluidCase c(smallTube(), settings, comm, fluidcase::Partitioner::slabs);
    const fields::LocalMesh& local = *c.local;
    fluid::ExtrudedPreconditioner split(local, true, false), dense(local, false, false);
    ASSERT_TRUE(split.available()) << split.reason();
    const int n = split.cellsPerLayer();
    EXPECT_EQ(split.blockSizes(), (std::vector<int>{n / 4, n / 4, n / 2}));
    EXPECT_EQ(dense.blockSizes(), (std::vector<int>{n}));
    std::vector<Real> face, outlet;
    coefficients(c, true, face, outlet);
    split.update(face, outlet);
    dense.update(face, outlet);
    std::vector<Real> r(static_cast<std::size_t>(local.numOwned()));
    for (std::size_t i = 0; i < r.size(); ++i) {
        std::mt19937_64 random(static_cast<std::uint64_t>(local.cell_global[i]) + 7);
        r[i] = std::uniform_real_distribution<Real>(-1.0, 1.0)(random);
    }
    std::vector<Real> z_split(r.size()), z_dense(r.size());
    split.apply(r, z_split);
    dense.apply(r, z_dense);
    Real difference = 0, scale = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
        difference = std::max(difference, std::abs(z_split[i] - z_dense[i]));
        scale = std::max(scale, std::abs(z_dense[i]));
    }
    EXPECT_LT(comm.max(difference), 1e-12 * comm.max(scale));
}

TEST(ExtrudedPreconditioner, IsRefusedOnMetisPartitions) {
    const parallel::Communicator comm;
    if (comm.size() < 2)
        GTEST_SKIP() << "needs 2 ranks";
    fluid::FluidSettings settings;
    settings.pressure_preconditioner = fluid::PressurePreconditioner::petsc;
    const fluidcase::FluidCase c(smallTube(), settings, comm, fluidcase::Partitioner::metis);
    const fluid::ExtrudedPreconditioner preconditioner(*c.local);
    EXPECT_FALSE(preconditioner.available());
    EXPECT_FALSE(preconditioner.reason().empty());
    // Asked for explicitly, the solver says which key and why; auto falls back to PETSc's.
    settings.pressure_preconditioner = fluid::PressurePreconditioner::extruded;
    try {
        fluid::FluidSolver solver(*c.local, settings);
        ADD_FAILURE() << "extruded accepted on a METIS partition";
    } catch (const InputError& error) {
        EXPECT_NE(std::string(error.what()).find("fluid.pressure_preconditioner"),
                  std::string::npos)
            << error.what();
    }
    settings.pressure_preconditioner = fluid::PressurePreconditioner::automatic;
    const fluid::FluidSolver solver(*c.local, settings);
    EXPECT_EQ(solver.pressureSolverName(), "cg/gamg");
}

// A porous plug (ε = 0.45 in a band of layers and varying across them, Ergun-like K) for 20
// steps: with every solve converged tightly both preconditioners reach the same fields (1e-8,
// as test_fluid_partition's tolerance for converged solutions), the extruded one in fewer
// pressure iterations.
TEST(ExtrudedPreconditioner, GivesGamgsSolutionInFewerIterations) {
    const parallel::Communicator comm;
    std::vector<std::vector<Vec3>> velocities;
    std::vector<int> iterations;
    for (const auto kind :
         {fluid::PressurePreconditioner::petsc, fluid::PressurePreconditioner::extruded}) {
        fluid::FluidSettings settings;
        settings.pressure_preconditioner = kind;
        settings.pressure_absolute_tolerance = 1e-15;
        settings.pressure_relative_tolerance = 1e-12;
        settings.pressure_final_relative_tolerance = 1e-12;
        settings.momentum_absolute_tolerance = 1e-15;
        settings.momentum_relative_tolerance = 1e-12;
        settings.momentum_max_iterations = 200;
        fluidcase::FluidCase c(smallTube(), settings, comm, fluidcase::Partitioner::slabs);
        EXPECT_EQ(c.solver->pressureSolverName(),
                  kind == fluid::PressurePreconditioner::petsc ? "cg/gamg" : "cg/shell");
        const fields::LocalMesh& local = *c.local;
        fields::ScalarField eps(static_cast<std::size_t>(local.numLocal()), 1.0);
        fields::VectorField u(eps.size(), Vec3(0, 0, 0.137));
        for (std::size_t i = 0; i < eps.size(); ++i) {
            const Vec3& x = local.centre[i];
            if (x.z() > 0.03 && x.z() < 0.06) {
                eps[i] = 0.45 + 0.1 * x.x() / 0.0127;
                u[i] /= eps[i];
                if (i < c.owned())
                    c.solver->dragCoefficient()[i] = 5.0e4;
            }
        }
        c.solver->voidFraction() = eps;
        c.solver->setInitialVoidFraction(eps);
        c.solver->setVelocity(u);
        int count = 0;
        for (int s = 0; s < 20; ++s) {
            const fluid::StepReport report = c.solver->step();
            for (const auto& solve : report.pressure)
                count += solve.iterations;
        }
        iterations.push_back(count);
        velocities.push_back(
            fields::gatherGlobal(local, std::span<const Vec3>(c.solver->velocity())));
    }
    Real difference = 0, scale = 0;
    for (std::size_t i = 0; i < velocities[0].size(); ++i) {
        difference = std::max(difference, (velocities[1][i] - velocities[0][i]).norm());
        scale = std::max(scale, velocities[0][i].norm());
    }
    EXPECT_LT(difference / scale, 1e-8);
    EXPECT_LT(iterations[1], iterations[0]);
}
