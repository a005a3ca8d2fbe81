#pragma once
// Domain decomposition: which rank owns which mesh cell. The mesh is replicated on every rank,
// so a partition is just the owner of every global cell. Two partitioners: axial slabs
// (contiguous ranges of layers, the default for the tube) and METIS k-way (general meshes or
// many ranks). Both are deterministic and need no communication, so every rank computes the
// same partition from the same mesh; checkSameOnAllRanks() verifies that with one reduction,
// which is cheaper than broadcasting the owner array and catches a rank fed different data.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace tubebed::parallel {

class Communicator;

// Cell adjacency in compressed-row form: the neighbours of cell c are
// adjacency[offsets[c] .. offsets[c+1]). Symmetric, without self-loops.
struct CsrGraph {
    std::vector<std::int64_t> offsets{0};
    std::vector<std::int64_t> adjacency;

    std::int64_t numVertices() const { return static_cast<std::int64_t>(offsets.size()) - 1; }
    std::span<const std::int64_t> neighbours(std::int64_t cell) const {
        return {adjacency.data() + offsets[static_cast<std::size_t>(cell)],
                adjacency.data() + offsets[static_cast<std::size_t>(cell) + 1]};
    }
};

// Throws InternalError unless the graph is well formed (monotone offsets, indices in range,
// symmetric, no self-loops): METIS and the halo plan both rely on it.
void checkGraph(const CsrGraph& graph);

struct Partition {
    int num_parts = 1;
    std::vector<int> owner; // per global cell

    std::int64_t numCells() const { return static_cast<std::int64_t>(owner.size()); }
    // Global ids of the part's cells, ascending.
    std::vector<std::int64_t> cellsOf(int part) const;
};

// Contiguous layer ranges; part k gets layers [first_k, first_{k+1}). Cuts are placed at the
// layer boundary nearest to k/parts of the total cost, so no part exceeds the mean by more
// than one layer's cost (barring the one-layer minimum). layer_cost empty = uniform.
// Throws InputError if parts > num_layers.
Partition partitionSlabs(int num_layers, int cells_per_layer, std::span<const double> layer_cost,
                         int parts);
Partition partitionSlabs(int num_layers, int cells_per_layer, int parts);

// The layer range [first, last) that slab part `part` covers (slab partitions only).
struct LayerRange {
    int first = 0;
    int last = 0;
};
LayerRange slabLayers(const Partition& slabs, int cells_per_layer, int part);

// METIS k-way (recursive bisection if k-way leaves a part empty), fixed seed, contiguous
// parts requested. vertex_weights (optional, ≥ 0, per cell) are scaled to integers.
// Throws InputError if the graph has fewer cells than parts.
Partition partitionMetis(const CsrGraph& graph, int parts,
                         std::span<const double> vertex_weights = {});

struct PartitionReport {
    int num_parts = 0;
    std::vector<std::int64_t> cells_per_part;
    std::int64_t edge_cut = 0; // undirected graph edges whose ends have different owners
    std::vector<std::vector<int>> neighbour_parts; // per part, ascending
    double imbalance = 1;                          // largest part / mean part (cells)

    std::string format() const;
};

PartitionReport report(const Partition& partition, const CsrGraph& graph);

// Throws Fault unless every rank holds the same partition (compared through a hash).
void checkSameOnAllRanks(const Communicator& comm, const Partition& partition);

} // namespace tubebed::parallel
