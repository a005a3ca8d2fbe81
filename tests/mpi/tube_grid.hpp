#pragma once
// A synthetic extruded grid for the parallel tests, standing in for the tube mesh: an
// nx×ny rectangle of hex cells per layer (optionally only those whose centre lies inside the
// inscribed circle, like a tube cross-section), extruded over a number of layers and numbered
// layer by layer. Provides exactly what the mesh gives the parallel module: the face-adjacency
// graph in CSR form and the bounding box of every cell.

#include "parallel/ghosts.hpp"
#include "parallel/partition.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace tubebed::testing {

struct TubeGrid {
    int nx = 0; // cells along x and y before masking
    int ny = 0;
    int layers = 0;
    double cell_size = 0;                   // lateral edge
    double layer_height = 0;                // axial edge
    std::vector<std::array<int, 2>> column; // (i, j) of each in-layer cell
    std::vector<int> in_layer;              // j*nx + i -> in-layer index, -1 if masked
    parallel::CsrGraph graph;
    std::vector<parallel::CellBox> boxes;

    int cellsPerLayer() const { return static_cast<int>(column.size()); }
    std::int64_t numCells() const { return static_cast<std::int64_t>(layers) * cellsPerLayer(); }
    // Global cell at lattice position (i, j, k), or -1 outside the grid.
    std::int64_t cellAt(int i, int j, int k) const {
        if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= layers)
            return -1;
        const int c = in_layer[static_cast<std::size_t>(j * nx + i)];
        return c < 0 ? -1 : static_cast<std::int64_t>(k) * cellsPerLayer() + c;
    }
    std::array<int, 3> latticeOf(std::int64_t cell) const {
        const auto per_layer = cellsPerLayer();
        const auto k = static_cast<int>(cell / per_layer);
        const auto& ij = column[static_cast<std::size_t>(cell % per_layer)];
        return {ij[0], ij[1], k};
    }
};

inline TubeGrid makeLayeredGrid(int nx, int ny, int layers, double cell_size, double layer_height,
                                bool round) {
    TubeGrid grid;
    grid.nx = nx;
    grid.ny = ny;
    grid.layers = layers;
    grid.cell_size = cell_size;
    grid.layer_height = layer_height;
    grid.in_layer.assign(static_cast<std::size_t>(nx * ny), -1);
    const double radius = 0.5 * std::min(nx, ny);
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const double x = i + 0.5 - 0.5 * nx;
            const double y = j + 0.5 - 0.5 * ny;
            if (round && x * x + y * y > radius * radius)
                continue;
            grid.in_layer[static_cast<std::size_t>(j * nx + i)] =
                static_cast<int>(grid.column.size());
            grid.column.push_back({i, j});
        }
    grid.graph.offsets.assign(1, 0);
    for (std::int64_t c = 0; c < grid.numCells(); ++c) {
        const auto [i, j, k] = grid.latticeOf(c);
        // Ascending global id: below, then in-layer (j-1, i-1, i+1, j+1), then above.
        const std::int64_t candidates[] = {grid.cellAt(i, j, k - 1), grid.cellAt(i, j - 1, k),
                                           grid.cellAt(i - 1, j, k), grid.cellAt(i + 1, j, k),
                                           grid.cellAt(i, j + 1, k), grid.cellAt(i, j, k + 1)};
        for (std::int64_t d : candidates)
            if (d >= 0)
                grid.graph.adjacency.push_back(d);
        grid.graph.offsets.push_back(static_cast<std::int64_t>(grid.graph.adjacency.size()));
        parallel::CellBox box;
        box.lo = Vec3(i * cell_size, j * cell_size, k * layer_height);
        box.hi = Vec3((i + 1) * cell_size, (j + 1) * cell_size, (k + 1) * layer_height);
        grid.boxes.push_back(box);
    }
    return grid;
}

// An across×across square masked to its inscribed disc: a tube cross-section.
inline TubeGrid makeTubeGrid(int across, int layers, double cell_size, double layer_height) {
    return makeLayeredGrid(across, across, layers, cell_size, layer_height, true);
}

} // namespace tubebed::testing
