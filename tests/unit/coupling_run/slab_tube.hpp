#pragma once
// The paper's kind of tube (an O-grid) cut into slabs over this communicator, with the local mesh
// of a halo deep enough for a void fraction model's support (or depth 1): the set-up of the
// tests that check a coupling operator on the tube itself.

#include "coupling/void_fraction.hpp"
#include "fields/local_mesh.hpp"
#include "mesh/ogrid.hpp"
#include "parallel/halo.hpp"
#include "parallel/partition.hpp"

namespace tubebed::tests {

struct SlabTube {
    SlabTube(const parallel::Communicator& comm, const mesh::OGridSpec& spec,
             const coupling::VoidFractionSettings* void_fraction = nullptr)
        : mesh(mesh::buildOGrid(spec)),
          partition(parallel::partitionSlabs(mesh.numLayers(),
                                             static_cast<int>(mesh.cellsPerLayer()), comm.size())),
          plan(parallel::HaloPlan::build(
              comm, graphOf(mesh), partition,
              void_fraction ? coupling::requiredHaloDepth(mesh, *void_fraction) : 1)),
          local(mesh, partition, plan, comm) {}
    SlabTube(const SlabTube&) = delete; // the local mesh refers to the members
    SlabTube& operator=(const SlabTube&) = delete;

    static parallel::CsrGraph graphOf(const mesh::Mesh& mesh) {
        parallel::CsrGraph graph;
        graph.offsets = mesh.adjacencyOffsets();
        graph.adjacency = mesh.adjacency();
        return graph;
    }

    mesh::Mesh mesh;
    parallel::Partition partition;
    parallel::HaloPlan plan;
    fields::LocalMesh local;
};

} // namespace tubebed::tests
