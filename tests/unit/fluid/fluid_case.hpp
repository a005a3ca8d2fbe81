#pragma once
// Shared set-up of the fluid validation tests: an O-grid tube, a partition of it over a
// communicator, the local mesh and a solver, plus functions that reduce fields over layers.

#include "core/log.hpp"
#include "fields/cell_field.hpp"
#include "fields/local_mesh.hpp"
#include "fluid/fluid_solver.hpp"
#include "mesh/ogrid.hpp"
#include "parallel/communicator.hpp"
#include "parallel/halo.hpp"
#include "parallel/partition.hpp"

#include <cmath>
#include <memory>
#include <vector>

namespace tubebed::fluidcase {

enum class Partitioner { slabs, metis };

struct FluidCase {
    std::unique_ptr<mesh::Mesh> mesh;
    parallel::Partition partition;
    std::unique_ptr<parallel::HaloPlan> plan;
    std::unique_ptr<fields::LocalMesh> local;
    std::unique_ptr<fluid::FluidSolver> solver;

    FluidCase(const mesh::OGridSpec& spec, const fluid::FluidSettings& settings,
              const parallel::Communicator& comm = {}, Partitioner partitioner = Partitioner::slabs)
        : mesh(std::make_unique<mesh::Mesh>(mesh::buildOGrid(spec))) {
        const parallel::CsrGraph graph = fields::cellGraph(*mesh);
        partition =
            partitioner == Partitioner::slabs
                ? parallel::partitionSlabs(mesh->numLayers(),
                                           static_cast<int>(mesh->cellsPerLayer()), comm.size())
                : parallel::partitionMetis(graph, comm.size());
        plan = std::make_unique<parallel::HaloPlan>(
            parallel::HaloPlan::build(comm, graph, partition, 1));
        local = std::make_unique<fields::LocalMesh>(*mesh, partition, *plan, comm);
        solver = std::make_unique<fluid::FluidSolver>(*local, settings);
    }

    std::size_t owned() const { return static_cast<std::size_t>(local->numOwned()); }
};

// A slip-wall tube at the inflow Ū, with the pressure and momentum solved far below the
// truncation errors the tests measure (the 1-D validations: no wall layer, exact references).
inline fluid::FluidSettings slipWallSettings(Real inlet_velocity, Real dt) {
    fluid::FluidSettings settings;
    settings.inlet_velocity = inlet_velocity;
    settings.slip_wall = true;
    settings.dt = dt;
    settings.pressure_absolute_tolerance = 1e-14;
    settings.pressure_relative_tolerance = 1e-12;
    settings.pressure_final_relative_tolerance = 1e-12;
    settings.momentum_absolute_tolerance = 1e-12;
    return settings;
}

// Diameter of the O-grid whose inscribed wall polygon (4·core_cells sides) has the area of
// the circle of diameter `diameter`.
inline Real equalAreaDiameter(Real diameter, int core_cells) {
    const Real sides = 4.0 * core_cells;
    const Real pi = constants::pi;
    return diameter * std::sqrt(2.0 * pi / (sides * std::sin(2.0 * pi / sides)));
}

// Volume-weighted mean of a cell field (owned entries) over one layer, on every rank.
inline Real layerMean(const FluidCase& c, const std::vector<Real>& field, int layer) {
    double sums[2] = {0.0, 0.0};
    for (std::size_t i = 0; i < c.owned(); ++i)
        if (c.mesh->layerOf(c.local->cell_global[i]) == layer) {
            sums[0] += c.local->volume[i] * field[i];
            sums[1] += c.local->volume[i];
        }
    c.local->comm().sumInPlace(std::span<double>(sums, 2));
    return sums[0] / sums[1];
}

} // namespace tubebed::fluidcase
