// Validation 5: the same 100 steps of the entrance-flow case on 1 rank and on 2 ranks, with
// slab and METIS partitions, agree to 1e-8 when every solve is converged tightly (1e-12):
// multigrid aggregates per rank and Gauss–Seidel sweeps per rank, so only converged
// solutions can agree.
#include "fluid_case.hpp"

#include <gtest/gtest.h>

using namespace tubebed;

namespace {

struct Fields {
    std::vector<Vec3> u;
    std::vector<Real> p;
};

fluid::FluidSettings tightSettings() {
    fluid::FluidSettings settings; // the paper's inlet and step, water, laminar, ε = 1
    settings.pressure_absolute_tolerance = 1e-15;
    settings.pressure_relative_tolerance = 1e-12;
    settings.pressure_final_relative_tolerance = 1e-12;
    settings.momentum_absolute_tolerance = 1e-15;
    settings.momentum_relative_tolerance = 1e-12;
    settings.momentum_max_iterations = 200;
    return settings;
}

Fields run(const parallel::Communicator& comm, fluidcase::Partitioner partitioner, int steps) {
    mesh::OGridSpec spec;
    spec.diameter = 0.0254;
    spec.length = 0.45;
    spec.core_cells = 4;
    spec.radial_cells = 4;
    spec.axial_layers = 50; // the 4 000-cell tube
    fluidcase::FluidCase c(spec, tightSettings(), comm, partitioner);
    c.solver->setVelocity(
        fields::VectorField(static_cast<std::size_t>(c.local->numLocal()), Vec3(0, 0, 0.137)));
    for (int s = 0; s < steps; ++s)
        c.solver->step();
    Fields result;
    result.u = fields::gatherGlobal(*c.local, std::span<const Vec3>(c.solver->velocity()));
    const fields::ScalarField p = c.solver->modifiedPressure();
    result.p = fields::gatherGlobal(*c.local, std::span<const Real>(p));
    return result;
}

// max |a − b| / max |b| for velocity and pressure.
std::pair<Real, Real> difference(const Fields& a, const Fields& b) {
    Real du = 0, u_scale = 0, dp = 0, p_scale = 0;
    for (std::size_t i = 0; i < a.u.size(); ++i) {
        du = std::max(du, (a.u[i] - b.u[i]).norm());
        u_scale = std::max(u_scale, b.u[i].norm());
        dp = std::max(dp, std::abs(a.p[i] - b.p[i]));
        p_scale = std::max(p_scale, std::abs(b.p[i]));
    }
    return {du / u_scale, dp / p_scale};
}

} // namespace

TEST(FluidPartition, OneRankTwoRanksSlabsMetis) {
    const parallel::Communicator world;
    const int steps = 100;
    // Every rank computes the 1-rank reference on its own.
    const Fields serial =
        run(parallel::Communicator(MPI_COMM_SELF), fluidcase::Partitioner::slabs, steps);
    const Fields slabs = run(world, fluidcase::Partitioner::slabs, steps);
    const Fields metis = run(world, fluidcase::Partitioner::metis, steps);
    const auto [slab_u, slab_p] = difference(slabs, serial);
    const auto [metis_u, metis_p] = difference(metis, serial);
    logInfo() << "partition: " << world.size() << " ranks vs 1 after " << steps
              << " steps: slabs |du| " << slab_u << ", |dp| " << slab_p << "; METIS |du| "
              << metis_u << ", |dp| " << metis_p;
    // Issue tolerance: 1e-8 relative with all solves converged to 1e-12.
    EXPECT_LE(slab_u, 1e-8);
    EXPECT_LE(slab_p, 1e-8);
    EXPECT_LE(metis_u, 1e-8);
    EXPECT_LE(metis_p, 1e-8);
}
