#pragma once
// The decomposed tube every run and self-test starts from: the mesh (replicated on every rank),
// its cell graph, the partition chosen by the case, the halo plan and the cells' bounding boxes
// that the ghost plans need.

#include "config/case.hpp"
#include "mesh/mesh.hpp"
#include "parallel/communicator.hpp"
#include "parallel/ghosts.hpp"
#include "parallel/halo.hpp"
#include "parallel/partition.hpp"

#include <vector>

namespace tubebed::app {

struct Domain {
    mesh::Mesh mesh;
    parallel::CsrGraph graph;
    parallel::Partition partition;
    parallel::HaloPlan halo;
    std::vector<parallel::CellBox> cell_boxes; // per global cell

    // The rank owning the cell that holds `position`, or -1 outside the tube; in `cuts`, another
    // partition of the same mesh, when given.
    int ownerOf(const Vec3& position, const parallel::Partition* cuts = nullptr) const;
};

// Throws InputError naming the species whose beads do not fit the mesh's tube.
void checkSpeciesFit(const config::Case& simulation_case, const mesh::Mesh& mesh);

// Builds (or reads) the mesh, partitions it and builds the halo plan; logs the mesh quality and
// the partition report. Collective.
Domain buildDomain(const config::Case& simulation_case, const parallel::Communicator& comm);

// The same mesh on another slab partition, with its halo plan: what a rebalance of a slab run
// rebuilds. Collective.
Domain repartitionedDomain(const Domain& from, const config::Case& simulation_case,
                           const parallel::Communicator& comm, parallel::Partition partition);

} // namespace tubebed::app
