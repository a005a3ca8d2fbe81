// Partitioners and the partition report, serially (no MPI calls). Checks are exact except the
// balance bounds, each justified where it is stated.

#include "core/error.hpp"
#include "parallel/partition.hpp"
#include "tube_grid.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <gtest/gtest.h>
#include <numeric>
#include <set>

namespace tubebed::parallel {
namespace {

std::vector<double> partCosts(const Partition& p, int cells_per_layer,
                              const std::vector<double>& layer_cost) {
    std::vector<double> cost(static_cast<std::size_t>(p.num_parts), 0.0);
    for (std::size_t l = 0; l < layer_cost.size(); ++l)
        cost[static_cast<std::size_t>(p.owner[l * static_cast<std::size_t>(cells_per_layer)])] +=
            layer_cost[l];
    return cost;
}

// Layers are whole, contiguous, in order, and every part has at least one.
void expectContiguousSlabs(const Partition& p, int layers, int cells_per_layer) {
    ASSERT_EQ(p.numCells(), static_cast<std::int64_t>(layers) * cells_per_layer);
    int previous = 0;
    std::set<int> seen;
    for (int l = 0; l < layers; ++l) {
        const int part = p.owner[static_cast<std::size_t>(l * cells_per_layer)];
        for (int c = 0; c < cells_per_layer; ++c)
            EXPECT_EQ(p.owner[static_cast<std::size_t>(l * cells_per_layer + c)], part);
        EXPECT_TRUE(part == previous || part == previous + 1) << "layer " << l;
        previous = part;
        seen.insert(part);
    }
    EXPECT_EQ(static_cast<int>(seen.size()), p.num_parts);
    EXPECT_EQ(p.owner.front(), 0);
    EXPECT_EQ(p.owner.back(), p.num_parts - 1);
}

TEST(SlabPartition, UniformLayersSplitEvenly) {
    const Partition p = partitionSlabs(100, 7, 8);
    expectContiguousSlabs(p, 100, 7);
    for (int part = 0; part < 8; ++part) {
        const LayerRange range = slabLayers(p, 7, part);
        const int count = range.last - range.first;
        EXPECT_TRUE(count == 12 || count == 13) << "part " << part << ": " << count;
    }
}

TEST(SlabPartition, BalancesNonUniformCost) {
    // A dense bed in the lower third (cost 10 per layer), a dilute freeboard above (cost 1),
    // with some noise: the cuts must crowd into the bed.
    const int layers = 120;
    std::vector<double> cost(layers);
    for (int l = 0; l < layers; ++l)
        cost[static_cast<std::size_t>(l)] = (l < 40 ? 10.0 : 1.0) + 0.1 * (l % 7);
    for (int parts : {2, 3, 5, 8, 16}) {
        const Partition p = partitionSlabs(layers, 4, cost, parts);
        expectContiguousSlabs(p, layers, 4);
        const auto costs = partCosts(p, 4, cost);
        const double total = std::accumulate(cost.begin(), cost.end(), 0.0);
        const double largest_layer = *std::max_element(cost.begin(), cost.end());
        // Each cut sits within half a layer of its ideal position, so a part exceeds the mean by
        // at most one layer's cost.
        for (double c : costs)
            EXPECT_LE(c, total / parts + largest_layer + 1e-12) << parts << " parts";
        // The first slab lies in the dear bed, so it gets fewer layers than an equal split.
        EXPECT_LT(slabLayers(p, 4, 0).last, layers / parts);
    }
}

TEST(SlabPartition, SkewedCostStillGivesEveryPartALayer) {
    std::vector<double> cost(10, 0.0);
    cost[9] = 1.0; // all the work in the top layer
    const Partition p = partitionSlabs(10, 3, cost, 4);
    expectContiguousSlabs(p, 10, 3);
    EXPECT_EQ(slabLayers(p, 3, 3).first, 9);
    const Partition zero = partitionSlabs(10, 3, std::vector<double>(10, 0.0), 5);
    for (int part = 0; part < 5; ++part) {
        const LayerRange range = slabLayers(zero, 3, part);
        EXPECT_EQ(range.last - range.first, 2); // no cost at all: equal layer counts
    }
}

TEST(SlabPartition, RejectsMorePartsThanLayers) {
    EXPECT_THROW(partitionSlabs(4, 10, 5), InputError);
    EXPECT_THROW(partitionSlabs(4, 10, 0), InputError);
    EXPECT_NO_THROW(partitionSlabs(4, 10, 4));
}

TEST(MetisPartition, CoversAllCellsAndIsDeterministic) {
    const auto grid = testing::makeTubeGrid(8, 12, 1.0, 1.0);
    checkGraph(grid.graph);
    for (int parts : {1, 2, 3, 8, 32}) {
        const Partition p = partitionMetis(grid.graph, parts);
        ASSERT_EQ(p.numCells(), grid.numCells());
        EXPECT_EQ(p.num_parts, parts);
        std::vector<std::int64_t> count(static_cast<std::size_t>(parts), 0);
        for (int owner : p.owner) {
            ASSERT_GE(owner, 0);
            ASSERT_LT(owner, parts);
            ++count[static_cast<std::size_t>(owner)];
        }
        for (int part = 0; part < parts; ++part)
            EXPECT_GT(count[static_cast<std::size_t>(part)], 0) << parts << " parts";
        EXPECT_EQ(partitionMetis(grid.graph, parts).owner, p.owner);
        // METIS balances to within a few percent (k-way default tolerance 3%) plus rounding to
        // whole cells; 624 cells in 32 parts of 19.5 means ±1–2 cells, hence the 1.15.
        EXPECT_LT(report(p, grid.graph).imbalance, 1.15) << parts << " parts";
    }
    EXPECT_THROW(partitionMetis(grid.graph, static_cast<int>(grid.numCells()) + 1), InputError);
}

TEST(MetisPartition, VertexWeightsShiftTheBalance) {
    const auto grid = testing::makeTubeGrid(8, 12, 1.0, 1.0);
    // The lower half of the tube is three times as expensive.
    std::vector<double> weight(static_cast<std::size_t>(grid.numCells()));
    for (std::int64_t c = 0; c < grid.numCells(); ++c)
        weight[static_cast<std::size_t>(c)] = grid.latticeOf(c)[2] < 6 ? 3.0 : 1.0;
    const Partition p = partitionMetis(grid.graph, 4, weight);
    std::vector<double> load(4, 0.0);
    for (std::size_t c = 0; c < weight.size(); ++c)
        load[static_cast<std::size_t>(p.owner[c])] += weight[c];
    const double mean = std::accumulate(load.begin(), load.end(), 0.0) / 4;
    // Same tolerance reasoning as above, with cells now weighing up to 3.
    for (double l : load)
        EXPECT_LT(l, 1.15 * mean);
}

// Edge cut and neighbours recounted from the lattice, not from the graph.
void expectReportMatchesLattice(const testing::TubeGrid& grid, const Partition& p) {
    std::int64_t cut = 0;
    std::vector<std::set<int>> neighbours(static_cast<std::size_t>(p.num_parts));
    for (std::int64_t c = 0; c < grid.numCells(); ++c) {
        const auto [i, j, k] = grid.latticeOf(c);
        for (std::int64_t d :
             {grid.cellAt(i + 1, j, k), grid.cellAt(i, j + 1, k), grid.cellAt(i, j, k + 1)}) {
            if (d < 0)
                continue;
            const int a = p.owner[static_cast<std::size_t>(c)];
            const int b = p.owner[static_cast<std::size_t>(d)];
            if (a != b) {
                ++cut;
                neighbours[static_cast<std::size_t>(a)].insert(b);
                neighbours[static_cast<std::size_t>(b)].insert(a);
            }
        }
    }
    const PartitionReport r = report(p, grid.graph);
    EXPECT_EQ(r.edge_cut, cut);
    std::int64_t total = 0;
    for (int part = 0; part < p.num_parts; ++part) {
        const auto& listed = r.neighbour_parts[static_cast<std::size_t>(part)];
        EXPECT_EQ(std::set<int>(listed.begin(), listed.end()),
                  neighbours[static_cast<std::size_t>(part)]);
        EXPECT_TRUE(std::is_sorted(listed.begin(), listed.end()));
        EXPECT_EQ(r.cells_per_part[static_cast<std::size_t>(part)],
                  static_cast<std::int64_t>(p.cellsOf(part).size()));
        total += r.cells_per_part[static_cast<std::size_t>(part)];
    }
    EXPECT_EQ(total, grid.numCells());
    EXPECT_NE(r.format().find("edge cut " + std::to_string(cut)), std::string::npos) << r.format();
}

TEST(PartitionReport, EdgeCutMatchesBruteForce) {
    const auto grid = testing::makeTubeGrid(8, 12, 1.0, 1.0);
    for (int parts : {1, 2, 5}) {
        expectReportMatchesLattice(grid, partitionSlabs(grid.layers, grid.cellsPerLayer(), parts));
        expectReportMatchesLattice(grid, partitionMetis(grid.graph, parts));
    }
    // Slabs: the cut is one layer's axial faces per interface.
    const PartitionReport slabs = report(partitionSlabs(12, grid.cellsPerLayer(), 3), grid.graph);
    EXPECT_EQ(slabs.edge_cut, 2 * grid.cellsPerLayer());
    EXPECT_EQ(slabs.neighbour_parts[1], (std::vector<int>{0, 2}));
}

TEST(CsrGraph, CheckRejectsMalformedGraphs) {
    CsrGraph one_way;
    one_way.offsets = {0, 1, 1};
    one_way.adjacency = {1};
    EXPECT_THROW(checkGraph(one_way), InternalError);
    CsrGraph self_loop;
    self_loop.offsets = {0, 1};
    self_loop.adjacency = {0};
    EXPECT_THROW(checkGraph(self_loop), InternalError);
    CsrGraph fine;
    fine.offsets = {0, 1, 2};
    fine.adjacency = {1, 0};
    EXPECT_NO_THROW(checkGraph(fine));
}

TEST(Partitioners, TimingOn32000Cells) {
    // 16×20 = 320 cells per layer, 100 layers: the size of a coarse tube mesh.
    const auto grid = testing::makeLayeredGrid(16, 20, 100, 1.0, 1.0, false);
    ASSERT_EQ(grid.numCells(), 32000);
    for (int parts : {2, 8, 32}) {
        const auto t0 = std::chrono::steady_clock::now();
        const Partition slabs = partitionSlabs(grid.layers, grid.cellsPerLayer(), parts);
        const auto t1 = std::chrono::steady_clock::now();
        const Partition metis = partitionMetis(grid.graph, parts);
        const auto t2 = std::chrono::steady_clock::now();
        const auto ms = [](auto a, auto b) {
            return std::chrono::duration<double, std::milli>(b - a).count();
        };
        const auto rs = report(slabs, grid.graph);
        const auto rm = report(metis, grid.graph);
        std::printf("%lld cells, %d parts: slabs %.3f ms (cut %lld, imbalance %.3f), "
                    "METIS %.1f ms (cut %lld, imbalance %.3f)\n",
                    static_cast<long long>(grid.numCells()), parts, ms(t0, t1),
                    static_cast<long long>(rs.edge_cut), rs.imbalance, ms(t1, t2),
                    static_cast<long long>(rm.edge_cut), rm.imbalance);
        EXPECT_EQ(slabs.numCells(), grid.numCells());
        EXPECT_EQ(metis.numCells(), grid.numCells());
        // Generous: the cost is paid once per run, but minutes would mean something broke.
        EXPECT_LT(ms(t1, t2), 10000.0);
    }
}

} // namespace
} // namespace tubebed::parallel
