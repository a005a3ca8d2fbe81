// Slab and METIS partitioners, partition report.
#include "parallel/partition.hpp"

#include "core/error.hpp"
#include "parallel/communicator.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <metis.h>
#include <numeric>
#include <set>
#include <sstream>

namespace tubebed::parallel {

void checkGraph(const CsrGraph& graph) {
    if (graph.offsets.empty() || graph.offsets.front() != 0)
        throw InternalError("CsrGraph: offsets must start with 0");
    const std::int64_t n = graph.numVertices();
    if (graph.offsets.back() != static_cast<std::int64_t>(graph.adjacency.size()))
        throw InternalError("CsrGraph: last offset differs from the adjacency size");
    for (std::int64_t c = 0; c < n; ++c) {
        if (graph.offsets[static_cast<std::size_t>(c)] >
            graph.offsets[static_cast<std::size_t>(c) + 1])
            throw InternalError("CsrGraph: offsets decrease at vertex " + std::to_string(c));
        for (std::int64_t d : graph.neighbours(c)) {
            if (d < 0 || d >= n || d == c)
                throw InternalError("CsrGraph: bad neighbour " + std::to_string(d) + " of vertex " +
                                    std::to_string(c));
        }
    }
    // Symmetry: count each directed edge both ways through sorted neighbour lists.
    for (std::int64_t c = 0; c < n; ++c) {
        for (std::int64_t d : graph.neighbours(c)) {
            const auto back = graph.neighbours(d);
            if (std::find(back.begin(), back.end(), c) == back.end())
                throw InternalError("CsrGraph: edge " + std::to_string(c) + "->" +
                                    std::to_string(d) + " has no reverse");
        }
    }
}

std::vector<std::int64_t> Partition::cellsOf(int part) const {
    std::vector<std::int64_t> cells;
    for (std::size_t c = 0; c < owner.size(); ++c)
        if (owner[c] == part)
            cells.push_back(static_cast<std::int64_t>(c));
    return cells;
}

Partition partitionSlabs(int num_layers, int cells_per_layer, std::span<const double> layer_cost,
                         int parts) {
    if (parts < 1)
        throw InputError("slab partition: number of parts must be >= 1, got " +
                         std::to_string(parts));
    if (parts > num_layers)
        throw InputError("slab partition: " + std::to_string(parts) + " ranks but only " +
                         std::to_string(num_layers) + " layers (each rank needs one layer)");
    if (cells_per_layer < 1)
        throw InputError("slab partition: cells per layer must be >= 1");
    const auto layers = static_cast<std::size_t>(num_layers);
    std::vector<double> prefix(layers + 1, 0.0);
    if (layer_cost.empty()) {
        for (std::size_t l = 0; l < layers; ++l)
            prefix[l + 1] = static_cast<double>(l + 1);
    } else {
        if (layer_cost.size() != layers)
            throw InternalError("slab partition: layer_cost has " +
                                std::to_string(layer_cost.size()) + " entries for " +
                                std::to_string(num_layers) + " layers");
        for (std::size_t l = 0; l < layers; ++l) {
            if (!(layer_cost[l] >= 0) || !std::isfinite(layer_cost[l]))
                throw InternalError("slab partition: layer cost must be finite and >= 0");
            prefix[l + 1] = prefix[l] + layer_cost[l];
        }
        if (prefix[layers] <= 0) // nothing to balance: fall back to equal layer counts
            for (std::size_t l = 0; l < layers; ++l)
                prefix[l + 1] = static_cast<double>(l + 1);
    }
    const double total = prefix[layers];

    // cut[k] = first layer of part k; cut[parts] = num_layers.
    std::vector<int> cut(static_cast<std::size_t>(parts) + 1, 0);
    cut.back() = num_layers;
    for (int k = 1; k < parts; ++k) {
        const double target = total * k / parts;
        const int lowest = cut[static_cast<std::size_t>(k) - 1] + 1; // ≥ 1 layer for part k-1
        const int highest = num_layers - (parts - k);                // ≥ 1 layer each after
        // prefix is non-decreasing: find the first boundary at or above the target.
        auto it = std::lower_bound(prefix.begin() + lowest, prefix.begin() + highest + 1, target);
        int best = static_cast<int>(it - prefix.begin());
        if (best > highest)
            best = highest;
        if (best > lowest && target - prefix[static_cast<std::size_t>(best) - 1] <=
                                 prefix[static_cast<std::size_t>(best)] - target)
            best -= 1; // the boundary just below is as near (ties go to the lower one)
        cut[static_cast<std::size_t>(k)] = best;
    }

    Partition partition;
    partition.num_parts = parts;
    partition.owner.resize(layers * static_cast<std::size_t>(cells_per_layer));
    for (int k = 0; k < parts; ++k) {
        const auto begin = static_cast<std::size_t>(cut[static_cast<std::size_t>(k)]) *
                           static_cast<std::size_t>(cells_per_layer);
        const auto end = static_cast<std::size_t>(cut[static_cast<std::size_t>(k) + 1]) *
                         static_cast<std::size_t>(cells_per_layer);
        std::fill(partition.owner.begin() + static_cast<std::ptrdiff_t>(begin),
                  partition.owner.begin() + static_cast<std::ptrdiff_t>(end), k);
    }
    return partition;
}

Partition partitionSlabs(int num_layers, int cells_per_layer, int parts) {
    return partitionSlabs(num_layers, cells_per_layer, {}, parts);
}

LayerRange slabLayers(const Partition& slabs, int cells_per_layer, int part) {
    LayerRange range{-1, -1};
    const auto num_layers = static_cast<int>(slabs.numCells() / cells_per_layer);
    for (int l = 0; l < num_layers; ++l) {
        if (slabs.owner[static_cast<std::size_t>(l) * static_cast<std::size_t>(cells_per_layer)] !=
            part)
            continue;
        if (range.first < 0)
            range.first = l;
        range.last = l + 1;
    }
    if (range.first < 0)
        return {0, 0};
    return range;
}

namespace {

idx_t toIdx(std::int64_t value, const char* what) {
    if (value > std::numeric_limits<idx_t>::max())
        throw InputError(std::string("METIS: ") + what + " exceeds the range of METIS' idx_t (" +
                         std::to_string(value) + ")");
    return static_cast<idx_t>(value);
}

bool everyPartUsed(const std::vector<idx_t>& part, int parts) {
    std::vector<char> used(static_cast<std::size_t>(parts), 0);
    for (idx_t p : part)
        used[static_cast<std::size_t>(p)] = 1;
    return std::all_of(used.begin(), used.end(), [](char u) { return u != 0; });
}

} // namespace

Partition partitionMetis(const CsrGraph& graph, int parts, std::span<const double> vertex_weights) {
    const std::int64_t n = graph.numVertices();
    if (parts < 1)
        throw InputError("METIS partition: number of parts must be >= 1");
    if (parts > n)
        throw InputError("METIS partition: " + std::to_string(parts) + " parts for only " +
                         std::to_string(n) + " cells");
    Partition partition;
    partition.num_parts = parts;
    partition.owner.assign(static_cast<std::size_t>(n), 0);
    if (parts == 1)
        return partition;
#ifndef NDEBUG
    checkGraph(graph);
#endif

    // Debian's METIS uses 32-bit indices.
    std::vector<idx_t> xadj(graph.offsets.size());
    std::vector<idx_t> adjncy(graph.adjacency.size());
    for (std::size_t i = 0; i < xadj.size(); ++i)
        xadj[i] = toIdx(graph.offsets[i], "number of graph edges");
    for (std::size_t i = 0; i < adjncy.size(); ++i)
        adjncy[i] = static_cast<idx_t>(graph.adjacency[i]);

    // Weights to integers: the largest becomes 10^4, every cell keeps ≥ 1 (a cell always costs
    // some fluid work; METIS also misbehaves on zero-weight vertices).
    std::vector<idx_t> vwgt;
    if (!vertex_weights.empty()) {
        if (static_cast<std::int64_t>(vertex_weights.size()) != n)
            throw InternalError("METIS partition: one vertex weight per cell expected");
        const double largest = *std::max_element(vertex_weights.begin(), vertex_weights.end());
        if (largest > 0) {
            const double scale = std::min(1.0e4, 1.0e9 / static_cast<double>(n)) / largest;
            vwgt.resize(vertex_weights.size());
            for (std::size_t i = 0; i < vwgt.size(); ++i) {
                if (!(vertex_weights[i] >= 0))
                    throw InternalError("METIS partition: vertex weights must be >= 0");
                vwgt[i] =
                    std::max<idx_t>(1, static_cast<idx_t>(std::lround(vertex_weights[i] * scale)));
            }
        }
    }

    idx_t nvtxs = static_cast<idx_t>(n);
    idx_t ncon = 1;
    idx_t nparts = parts;
    idx_t edgecut = 0;
    std::vector<idx_t> part(static_cast<std::size_t>(n), 0);
    idx_t* weights = vwgt.empty() ? nullptr : vwgt.data();

    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_SEED] = 20240611; // fixed: the same partition on every run and rank
    options[METIS_OPTION_NUMBERING] = 0;
    options[METIS_OPTION_CONTIG] = 1;
    int status =
        METIS_PartGraphKway(&nvtxs, &ncon, xadj.data(), adjncy.data(), weights, nullptr, nullptr,
                            &nparts, nullptr, nullptr, options, &edgecut, part.data());
    if (status != METIS_OK || !everyPartUsed(part, parts)) {
        // k-way can leave a part empty on small graphs; recursive bisection does not.
        METIS_SetDefaultOptions(options);
        options[METIS_OPTION_SEED] = 20240611;
        options[METIS_OPTION_NUMBERING] = 0;
        status = METIS_PartGraphRecursive(&nvtxs, &ncon, xadj.data(), adjncy.data(), weights,
                                          nullptr, nullptr, &nparts, nullptr, nullptr, options,
                                          &edgecut, part.data());
        if (status != METIS_OK)
            throw Fault("METIS failed to partition " + std::to_string(n) + " cells into " +
                        std::to_string(parts) + " parts (status " + std::to_string(status) + ")");
        if (!everyPartUsed(part, parts))
            throw InputError("METIS left a part empty: " + std::to_string(parts) +
                             " parts are too many for " + std::to_string(n) + " cells");
    }
    for (std::size_t i = 0; i < part.size(); ++i)
        partition.owner[i] = static_cast<int>(part[i]);
    return partition;
}

PartitionReport report(const Partition& partition, const CsrGraph& graph) {
    TUBEBED_ASSERT(partition.numCells() == graph.numVertices());
    PartitionReport result;
    result.num_parts = partition.num_parts;
    const auto parts = static_cast<std::size_t>(partition.num_parts);
    result.cells_per_part.assign(parts, 0);
    std::vector<std::set<int>> neighbours(parts);
    std::int64_t directed_cut = 0;
    for (std::int64_t c = 0; c < graph.numVertices(); ++c) {
        const int p = partition.owner[static_cast<std::size_t>(c)];
        result.cells_per_part[static_cast<std::size_t>(p)] += 1;
        for (std::int64_t d : graph.neighbours(c)) {
            const int q = partition.owner[static_cast<std::size_t>(d)];
            if (q != p) {
                ++directed_cut;
                neighbours[static_cast<std::size_t>(p)].insert(q);
            }
        }
    }
    result.edge_cut = directed_cut / 2; // the graph lists every edge from both ends
    result.neighbour_parts.resize(parts);
    for (std::size_t p = 0; p < parts; ++p)
        result.neighbour_parts[p].assign(neighbours[p].begin(), neighbours[p].end());
    const auto largest =
        *std::max_element(result.cells_per_part.begin(), result.cells_per_part.end());
    const double mean = static_cast<double>(graph.numVertices()) / static_cast<double>(parts);
    result.imbalance = mean > 0 ? static_cast<double>(largest) / mean : 1.0;
    return result;
}

std::string PartitionReport::format() const {
    std::ostringstream out;
    const std::int64_t total =
        std::accumulate(cells_per_part.begin(), cells_per_part.end(), std::int64_t{0});
    out << "partition: " << num_parts << " parts, " << total << " cells, edge cut " << edge_cut
        << ", imbalance " << std::fixed << std::setprecision(3) << imbalance << "\n";
    for (std::size_t p = 0; p < cells_per_part.size(); ++p) {
        out << "  part " << p << ": " << cells_per_part[p] << " cells, neighbours";
        if (neighbour_parts[p].empty())
            out << " none";
        for (int q : neighbour_parts[p])
            out << ' ' << q;
        out << "\n";
    }
    return out.str();
}

void checkSameOnAllRanks(const Communicator& comm, const Partition& partition) {
    // FNV-1a over the owner array; equal min and max over ranks means equal everywhere.
    std::uint64_t hash = 1469598103934665603ull;
    auto mix = [&hash](std::uint64_t value) {
        hash ^= value;
        hash *= 1099511628211ull;
    };
    mix(static_cast<std::uint64_t>(partition.num_parts));
    for (int owner : partition.owner)
        mix(static_cast<std::uint64_t>(owner));
    const auto signed_hash = static_cast<std::int64_t>(hash >> 1);
    const auto cells = partition.numCells();
    if (comm.min(signed_hash) != comm.max(signed_hash) || comm.min(cells) != comm.max(cells))
        throw Fault("the ranks computed different partitions (different mesh or weights?)");
}

} // namespace tubebed::parallel
