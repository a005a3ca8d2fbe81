#include "app/domain.hpp"

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "io/case_mesh.hpp"

#include <utility>

namespace tubebed::app {

int Domain::ownerOf(const Vec3& position, const parallel::Partition* cuts) const {
    const GlobalId cell = mesh.locateNearest(position);
    return cell < 0 ? -1
                    : (cuts != nullptr ? *cuts : partition).owner[static_cast<std::size_t>(cell)];
}

namespace {

mesh::Mesh loadMesh(const config::Case& simulation_case) {
    ScopedTimer timer("setup.mesh");
    const double start = wallSeconds();
    // Every rank builds or reads the same mesh: cheaper than broadcasting it.
    mesh::Mesh mesh = io::loadCaseMesh(simulation_case.mesh);
    const mesh::MeshQuality quality = mesh.quality();
    logInfo() << "mesh: " << quality.cells << " cells (" << mesh.cellsPerLayer() << " per layer x "
              << mesh.numLayers() << " layers) from "
              << (simulation_case.mesh.file.empty() ? "the case's spec" : simulation_case.mesh.file)
              << ", min volume " << quality.min_volume << " m^3, max aspect ratio "
              << quality.max_aspect_ratio << ", max non-orthogonality "
              << quality.max_non_orthogonality_deg << " deg, max skewness " << quality.max_skewness
              << " (" << wallSeconds() - start << " s)";
    checkSpeciesFit(simulation_case, mesh);
    return mesh;
}

} // namespace

void checkSpeciesFit(const config::Case& simulation_case, const mesh::Mesh& mesh) {
    for (const config::Species& species : simulation_case.species)
        if (species.diameter >= 2.0 * mesh.wallRadius())
            throw InputError(simulation_case.source_path + ": species '" + species.name +
                             "' diameter " + std::to_string(species.diameter) +
                             " m does not fit the mesh's tube of diameter " +
                             std::to_string(2.0 * mesh.wallRadius()) + " m");
}

Domain buildDomain(const config::Case& simulation_case, const parallel::Communicator& comm) {
    Domain domain{loadMesh(simulation_case), {}, {}, {}, {}};
    const mesh::Mesh& mesh = domain.mesh;
    domain.graph.offsets = mesh.adjacencyOffsets();
    domain.graph.adjacency = mesh.adjacency();
    {
        ScopedTimer timer("setup.partition");
        const double start = wallSeconds();
        if (simulation_case.parallel.partitioner == config::Partitioner::slab)
            domain.partition = parallel::partitionSlabs(
                mesh.numLayers(), static_cast<int>(mesh.cellsPerLayer()), comm.size());
        else
            domain.partition = parallel::partitionMetis(domain.graph, comm.size());
        logInfo() << "partition: " << config::partitionerName(simulation_case.parallel.partitioner)
                  << " on " << comm.size() << (comm.size() == 1 ? " rank" : " ranks") << " ("
                  << wallSeconds() - start << " s)";
    }
    logInfo() << parallel::report(domain.partition, domain.graph).format();
    ScopedTimer timer("setup.halo");
    domain.halo = parallel::HaloPlan::build(comm, domain.graph, domain.partition,
                                            simulation_case.parallel.halo_depth);
    domain.cell_boxes.resize(static_cast<std::size_t>(mesh.numCells()));
    for (std::size_t c = 0; c < domain.cell_boxes.size(); ++c)
        domain.cell_boxes[c] = {mesh.cellLo()[c], mesh.cellHi()[c]};
    return domain;
}

Domain repartitionedDomain(const Domain& from, const config::Case& simulation_case,
                           const parallel::Communicator& comm, parallel::Partition partition) {
    if (simulation_case.parallel.partitioner != config::Partitioner::slab)
        throw InternalError("repartitionedDomain: slab partitions only");
    Domain domain{from.mesh, from.graph, std::move(partition), {}, from.cell_boxes};
    parallel::checkSameOnAllRanks(comm, domain.partition);
    ScopedTimer timer("setup.halo");
    domain.halo = parallel::HaloPlan::build(comm, domain.graph, domain.partition,
                                            simulation_case.parallel.halo_depth);
    return domain;
}

} // namespace tubebed::app
