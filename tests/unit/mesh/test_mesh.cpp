// Mesh construction and geometry: volumes against the exact polygon area, closed cells, face
// and patch counts, numbering, adjacency, grading, quality, and rejection of invalid input.

#include "core/error.hpp"
#include "mesh/mesh.hpp"
#include "mesh/ogrid.hpp"
#include "stock_specs.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <map>

using namespace tubebed;
using namespace tubebed::mesh;

namespace {

struct NamedSpec {
    const char* name;
    OGridSpec spec;
};

std::vector<NamedSpec> allSpecs() {
    return {{"tube-4k", stock::tube4k()},
            {"tube-32k", stock::tube32k()},
            {"graded", stock::gradedTube()}};
}

// Shoelace area of the polygon traced by the bottom edges of the wall faces of layer 0 (their
// first two vertices run counter-clockwise around the tube).
Real wallPolygonArea(const Mesh& mesh) {
    const PatchRange wall = mesh.patchRange(Patch::wall);
    Real twice_area = 0.0;
    for (GlobalId f = wall.start; f < wall.start + wall.count; ++f) {
        if (mesh.layerOf(mesh.owner()[static_cast<std::size_t>(f)]) != 0)
            continue;
        const Vec3& a = mesh.points()[static_cast<std::size_t>(mesh.faceVertices()[4 * f])];
        const Vec3& b = mesh.points()[static_cast<std::size_t>(mesh.faceVertices()[4 * f + 1])];
        twice_area += a.x() * b.y() - b.x() * a.y();
    }
    return 0.5 * twice_area;
}

} // namespace

TEST(OGrid, TotalVolumeIsPolygonAreaTimesLength) {
    for (const auto& [name, spec] : allSpecs()) {
        SCOPED_TRACE(name);
        const Mesh mesh = buildOGrid(spec);
        Real volume = 0.0;
        for (Real v : mesh.cellVolumes())
            volume += v;
        const Real radius = 0.5 * spec.diameter;
        const int sides = 4 * spec.core_cells;
        const Real polygon = wallPolygonArea(mesh);
        // Sums of ~1e4–1e5 positive terms: rounding well below 1e-12 relative.
        EXPECT_NEAR(volume, polygon * spec.length, 1e-12 * volume);
        // The wall nodes form the regular inscribed polygon, area (n/2) R² sin(2π/n).
        const Real regular = 0.5 * sides * radius * radius * std::sin(2.0 * constants::pi / sides);
        EXPECT_NEAR(polygon, regular, 1e-12 * regular);
        // Against the circle: the deficit is exactly 1 − sin(2π/n)/(2π/n) (2.5 % at n = 16,
        // 0.64 % at n = 32), so the volume is below πR²L by that fraction and no more.
        const Real cylinder = constants::pi * radius * radius * spec.length;
        const Real deficit =
            1.0 - std::sin(2.0 * constants::pi / sides) / (2.0 * constants::pi / sides);
        EXPECT_LT(volume, cylinder);
        EXPECT_NEAR((cylinder - volume) / cylinder, deficit, 1e-12);
    }
}

TEST(OGrid, CellsAreClosedAndPrismsHaveExactCentroids) {
    for (const auto& [name, spec] : allSpecs()) {
        SCOPED_TRACE(name);
        const Mesh mesh = buildOGrid(spec);
        const auto cells = static_cast<std::size_t>(mesh.numCells());
        std::vector<Vec3> sum(cells, Vec3::Zero());
        std::vector<Real> largest(cells, 0.0);
        for (std::size_t f = 0; f < static_cast<std::size_t>(mesh.numFaces()); ++f) {
            const Vec3& area = mesh.faceAreaVectors()[f];
            const auto owner = static_cast<std::size_t>(mesh.owner()[f]);
            sum[owner] += area;
            largest[owner] = std::max(largest[owner], area.norm());
            if (mesh.isInternal(static_cast<GlobalId>(f))) {
                const auto neighbour = static_cast<std::size_t>(mesh.neighbour()[f]);
                sum[neighbour] -= area;
                largest[neighbour] = std::max(largest[neighbour], area.norm());
            }
        }
        for (std::size_t c = 0; c < cells; ++c) {
            // A closed surface has zero total area vector; six rounded terms stay far below 1e-12.
            ASSERT_LE(sum[c].norm(), 1e-12 * largest[c]) << "cell " << c;
            // Each cell is a straight prism over a planar quad: volume = quad area × height and
            // centroid = quad centroid at mid-height, from the shoelace formulas.
            const auto& v = mesh.cellVertices();
            Real twice_area = 0.0, cx = 0.0, cy = 0.0;
            for (int i = 0; i < 4; ++i) {
                const Vec3& a =
                    mesh.points()[static_cast<std::size_t>(v[8 * c + static_cast<std::size_t>(i)])];
                const Vec3& b = mesh.points()[static_cast<std::size_t>(
                    v[8 * c + static_cast<std::size_t>((i + 1) % 4)])];
                const Real cross = a.x() * b.y() - b.x() * a.y();
                twice_area += cross;
                cx += (a.x() + b.x()) * cross;
                cy += (a.y() + b.y()) * cross;
            }
            const int layer = mesh.layerOf(static_cast<GlobalId>(c));
            const Real z0 = mesh.layerZ()[static_cast<std::size_t>(layer)];
            const Real z1 = mesh.layerZ()[static_cast<std::size_t>(layer) + 1];
            const Real expected_volume = 0.5 * twice_area * (z1 - z0);
            const Vec3 expected_centre(cx / (3.0 * twice_area), cy / (3.0 * twice_area),
                                       0.5 * (z0 + z1));
            // Both formulas are exact; rounding in sums of a few terms of size R·h stays < 1e-12.
            ASSERT_NEAR(mesh.cellVolumes()[c], expected_volume, 1e-12 * expected_volume) << c;
            ASSERT_LE((mesh.cellCentres()[c] - expected_centre).norm(), 1e-12 * spec.diameter) << c;
        }
    }
}

TEST(OGrid, FaceAndPatchCounts) {
    for (const auto& [name, spec] : allSpecs()) {
        SCOPED_TRACE(name);
        const Mesh mesh = buildOGrid(spec);
        const GlobalId n = spec.core_cells, m = spec.radial_cells, layers = spec.axial_layers;
        const GlobalId quads = n * n + 4 * n * m;
        const GlobalId section_edges = 2 * quads - 2 * n; // 4·quads = 2·interior + 4n boundary
        EXPECT_EQ(mesh.numCells(), quads * layers);
        EXPECT_EQ(mesh.cellsPerLayer(), quads);
        EXPECT_EQ(mesh.numLayers(), layers);
        EXPECT_EQ(mesh.numPoints(), ((n + 1) * (n + 1) + 4 * n * m) * (layers + 1));
        EXPECT_EQ(mesh.numInternalFaces(), layers * section_edges + (layers - 1) * quads);
        EXPECT_EQ(mesh.patchRange(Patch::inlet).count, quads);
        EXPECT_EQ(mesh.patchRange(Patch::outlet).count, quads);
        EXPECT_EQ(mesh.patchRange(Patch::wall).count, 4 * n * layers);
        EXPECT_EQ(mesh.patchRange(Patch::inlet).start, mesh.numInternalFaces());
        EXPECT_EQ(mesh.patchRange(Patch::outlet).start, mesh.numInternalFaces() + quads);
        EXPECT_EQ(mesh.patchRange(Patch::wall).start + mesh.patchRange(Patch::wall).count,
                  mesh.numFaces());
    }
}

TEST(OGrid, PatchesLieWhereTheyShould) {
    const OGridSpec spec = stock::gradedTube();
    const Mesh mesh = buildOGrid(spec);
    const Real radius = 0.5 * spec.diameter;
    for (GlobalId f = mesh.numInternalFaces(); f < mesh.numFaces(); ++f) {
        const auto face = static_cast<std::size_t>(f);
        const Vec3& area = mesh.faceAreaVectors()[face];
        const Vec3& centre = mesh.faceCentres()[face];
        EXPECT_EQ(mesh.faceWeights()[face], 1.0);
        switch (mesh.patchOf(f)) {
        case Patch::inlet:
            EXPECT_EQ(centre.z(), 0.0); // a weighted average of zeros
            EXPECT_LT(area.z(), 0.0);
            EXPECT_EQ(mesh.layerOf(mesh.owner()[face]), 0);
            break;
        case Patch::outlet:
            EXPECT_NEAR(centre.z(), spec.length,
                        1e-15 * spec.length); // weighted average of equal z
            EXPECT_GT(area.z(), 0.0);
            EXPECT_EQ(mesh.layerOf(mesh.owner()[face]), spec.axial_layers - 1);
            break;
        case Patch::wall:
            EXPECT_GT(area.x() * centre.x() + area.y() * centre.y(), 0.0); // outward
            for (int i = 0; i < 4; ++i) {
                const Vec3& p = mesh.points()[static_cast<std::size_t>(
                    mesh.faceVertices()[4 * face + static_cast<std::size_t>(i)])];
                // cos² + sin² = 1 to a few ulps.
                EXPECT_NEAR(std::hypot(p.x(), p.y()), radius, 4e-16 * radius);
            }
            break;
        }
    }
    EXPECT_NEAR(mesh.wallRadius(), radius, 4e-16 * radius); // same bound as the nodes
}

TEST(OGrid, NumberingIsLayerByLayerAndFacesAreOrdered) {
    const OGridSpec spec = stock::tube4k();
    const Mesh mesh = buildOGrid(spec);
    const GlobalId per_layer = mesh.cellsPerLayer();
    for (GlobalId c = 0; c < mesh.numCells(); ++c) {
        const auto cell = static_cast<std::size_t>(c);
        const int layer = mesh.layerOf(c);
        ASSERT_EQ(layer, c / per_layer);
        ASSERT_EQ(mesh.cellLo()[cell].z(), mesh.layerZ()[static_cast<std::size_t>(layer)]);
        ASSERT_EQ(mesh.cellHi()[cell].z(), mesh.layerZ()[static_cast<std::size_t>(layer) + 1]);
        const auto below = static_cast<std::size_t>(c % per_layer); // same quad in layer 0
        // Pyramid heights are z differences of size L/50 taken from z up to L: rounding ~50 ulp.
        ASSERT_NEAR(mesh.cellCentres()[cell].x(), mesh.cellCentres()[below].x(),
                    1e-13 * spec.diameter);
        ASSERT_NEAR(mesh.cellCentres()[cell].y(), mesh.cellCentres()[below].y(),
                    1e-13 * spec.diameter);
        for (int i = 0; i < 8; ++i) { // the bounding box holds the vertices and is tight
            const Vec3& p = mesh.points()[static_cast<std::size_t>(
                mesh.cellVertices()[8 * cell + static_cast<std::size_t>(i)])];
            ASSERT_TRUE((p.array() >= mesh.cellLo()[cell].array()).all());
            ASSERT_TRUE((p.array() <= mesh.cellHi()[cell].array()).all());
        }
    }
    for (int k = 0; k <= spec.axial_layers; ++k) // uniform layers
        EXPECT_NEAR(mesh.layerZ()[static_cast<std::size_t>(k)], spec.length * k / spec.axial_layers,
                    1e-15);
    for (GlobalId f = 0; f < mesh.numInternalFaces(); ++f) {
        const auto face = static_cast<std::size_t>(f);
        ASSERT_LT(mesh.owner()[face], mesh.neighbour()[face]);
        if (f > 0) {
            ASSERT_LT(std::make_pair(mesh.owner()[face - 1], mesh.neighbour()[face - 1]),
                      std::make_pair(mesh.owner()[face], mesh.neighbour()[face]));
        }
        const Real w = mesh.faceWeights()[face];
        ASSERT_GT(w, 0.0);
        ASSERT_LT(w, 1.0);
        // Area vector out of the owner: towards the neighbour's centre.
        const Vec3 d = mesh.cellCentres()[static_cast<std::size_t>(mesh.neighbour()[face])] -
                       mesh.cellCentres()[static_cast<std::size_t>(mesh.owner()[face])];
        ASSERT_GT(d.dot(mesh.faceAreaVectors()[face]), 0.0);
        // Axial faces between equal layers sit halfway: the weight is ½ up to rounding.
        if (std::abs(mesh.faceAreaVectors()[face].normalized().z()) > 0.5) {
            ASSERT_NEAR(w, 0.5, 1e-12);
        }
    }
}

TEST(OGrid, AdjacencyIsSymmetricAndMatchesTheFaces) {
    const Mesh mesh = buildOGrid(stock::gradedTube());
    const auto& offsets = mesh.adjacencyOffsets();
    const auto& adjacency = mesh.adjacency();
    ASSERT_EQ(offsets.size(), static_cast<std::size_t>(mesh.numCells()) + 1);
    EXPECT_EQ(offsets.back(), 2 * mesh.numInternalFaces());
    const auto row = [&](std::int64_t c) {
        return std::vector<std::int64_t>(adjacency.begin() + offsets[static_cast<std::size_t>(c)],
                                         adjacency.begin() +
                                             offsets[static_cast<std::size_t>(c) + 1]);
    };
    for (std::int64_t c = 0; c < mesh.numCells(); ++c) {
        const auto neighbours = row(c);
        ASSERT_TRUE(std::is_sorted(neighbours.begin(), neighbours.end()));
        ASSERT_TRUE(std::adjacent_find(neighbours.begin(), neighbours.end()) == neighbours.end());
        ASSERT_GE(neighbours.size(), 3u); // a hex of this mesh touches at least 3 others
        ASSERT_LE(neighbours.size(), 6u);
        for (std::int64_t other : neighbours) {
            ASSERT_NE(other, c);
            const auto back = row(other);
            ASSERT_TRUE(std::binary_search(back.begin(), back.end(), c)) << c << " – " << other;
        }
    }
}

TEST(OGrid, RadialGradingIsGeometric) {
    OGridSpec spec = stock::gradedTube();
    spec.core_cells = 4; // a node row on the positive x axis (side 0, t = 0)
    const Mesh mesh = buildOGrid(spec);
    std::vector<Real> xs;
    for (const Vec3& p : mesh.points())
        if (p.z() == 0.0 && p.y() == 0.0 && p.x() >= spec.core_fraction * 0.5 * spec.diameter)
            xs.push_back(p.x());
    std::sort(xs.begin(), xs.end());
    ASSERT_EQ(xs.size(), static_cast<std::size_t>(spec.radial_cells) + 1);
    const Real ratio = std::pow(spec.radial_grading, 1.0 / (spec.radial_cells - 1));
    for (std::size_t k = 1; k + 1 < xs.size(); ++k) // differences of ~1e-2 values: 1e-10
        EXPECT_NEAR((xs[k + 1] - xs[k]) / (xs[k] - xs[k - 1]), ratio, 1e-10);
    EXPECT_NEAR((xs.back() - xs[xs.size() - 2]) / (xs[1] - xs[0]), spec.radial_grading, 1e-10);
    EXPECT_EQ(xs.back(), 0.5 * spec.diameter);
}

TEST(OGrid, QualityOfTheStockMeshes) {
    for (const auto& [name, spec] : allSpecs()) {
        SCOPED_TRACE(name);
        const Mesh mesh = buildOGrid(spec);
        const MeshQuality quality = mesh.quality();
        EXPECT_EQ(quality.cells, mesh.numCells());
        EXPECT_EQ(quality.min_volume,
                  *std::min_element(mesh.cellVolumes().begin(), mesh.cellVolumes().end()));
        EXPECT_GT(quality.min_volume, 0.0);
        EXPECT_GE(quality.max_aspect_ratio, 1.0);
        // Limits a collocated FV solver with non-orthogonal correction handles comfortably
        // (OpenFOAM warns above 70° and skewness 4).
        EXPECT_LT(quality.max_non_orthogonality_deg, 40.0);
        EXPECT_LT(quality.max_skewness, 1.0);
        EXPECT_GE(quality.max_skewness, 0.0);
    }
    // A box of unit cubes is perfect: aspect ratio 1, orthogonal, no skew.
    std::vector<Vec3> points;
    for (int k = 0; k <= 2; ++k)
        for (int j = 0; j <= 1; ++j)
            for (int i = 0; i <= 2; ++i)
                points.emplace_back(i, j, k);
    const auto id = [](int i, int j, int k) { return GlobalId(k * 6 + j * 3 + i); };
    std::vector<GlobalId> cells;
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 2; ++i)
            cells.insert(cells.end(), {id(i, 0, k), id(i + 1, 0, k), id(i + 1, 1, k), id(i, 1, k),
                                       id(i, 0, k + 1), id(i + 1, 0, k + 1), id(i + 1, 1, k + 1),
                                       id(i, 1, k + 1)});
    const Mesh box(points, cells, 2, {0.0, 1.0, 2.0});
    const MeshQuality perfect = box.quality();
    EXPECT_NEAR(perfect.max_aspect_ratio, 1.0, 1e-14);
    EXPECT_NEAR(perfect.max_non_orthogonality_deg, 0.0, 1e-6); // acos near 1 loses half the digits
    EXPECT_NEAR(perfect.max_skewness, 0.0, 1e-14);
    EXPECT_EQ(box.numInternalFaces(), 4);
}

TEST(OGrid, BowedCoreIsBetterThanStraight) {
    OGridSpec straight = stock::tube32k();
    straight.core_bow = 0.0;
    const MeshQuality bowed = buildOGrid(stock::tube32k()).quality();
    const MeshQuality flat = buildOGrid(straight).quality();
    EXPECT_LT(bowed.max_non_orthogonality_deg, flat.max_non_orthogonality_deg);
}

TEST(OGrid, RejectsInvalidSpecs) {
    OGridSpec spec = stock::tube4k();
    spec.core_fraction = 0.75; // core corners outside the circle
    EXPECT_THROW(buildOGrid(spec), InputError);
    spec = stock::tube4k();
    spec.radial_cells = 0;
    EXPECT_THROW(buildOGrid(spec), InputError);
    spec = stock::tube4k();
    spec.diameter = -1.0;
    EXPECT_THROW(buildOGrid(spec), InputError);
}

TEST(MeshConstruction, RejectsInvalidConnectivity) {
    std::vector<Vec3> points;
    for (int k = 0; k <= 1; ++k)
        for (int j = 0; j <= 1; ++j)
            for (int i = 0; i <= 1; ++i)
                points.emplace_back(i, j, k);
    const std::vector<GlobalId> good = {0, 1, 3, 2, 4, 5, 7, 6};
    EXPECT_NO_THROW(Mesh(points, good, 1, {0.0, 1.0}));
    const std::vector<GlobalId> clockwise = {0, 2, 3, 1, 4, 6, 7, 5};
    EXPECT_THROW(Mesh(points, clockwise, 1, {0.0, 1.0}), InputError);
    const std::vector<GlobalId> upside_down = {4, 5, 7, 6, 0, 1, 3, 2};
    EXPECT_THROW(Mesh(points, upside_down, 1, {0.0, 1.0}), InputError);
    const std::vector<GlobalId> out_of_range = {0, 1, 3, 2, 4, 5, 7, 8};
    EXPECT_THROW(Mesh(points, out_of_range, 1, {0.0, 1.0}), InputError);
    EXPECT_THROW(Mesh(points, good, 1, {0.0, 2.0}), InputError);      // top not at layer_z[1]
    EXPECT_THROW(Mesh(points, good, 1, {0.0, 0.5, 1.0}), InputError); // wrong layer count
}
