// Point location against brute force: every cell of the mesh tested with the exact predicate
// on its own vertices. Random points, and points exactly on vertices, faces and edges taken
// from the mesh, where several cells touch and the tie rule (smallest index) decides.

#include "mesh/mesh.hpp"
#include "mesh/ogrid.hpp"
#include "mesh/predicates.hpp"
#include "stock_specs.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <random>

using namespace tubebed;
using namespace tubebed::mesh;

namespace {

// Closed containment of p in the extruded hex, from the cell's own 8 vertices.
bool hexContains(const Mesh& mesh, GlobalId cell, const Vec3& p) {
    const auto& v = mesh.cellVertices();
    const auto vertex = [&](int i) -> const Vec3& {
        return mesh.points()[static_cast<std::size_t>(v[static_cast<std::size_t>(8 * cell + i)])];
    };
    if (p.z() < vertex(0).z() || p.z() > vertex(4).z())
        return false;
    for (int i = 0; i < 4; ++i) {
        const Vec3& a = vertex(i);
        const Vec3& b = vertex((i + 1) % 4);
        if (orient2d(a.x(), a.y(), b.x(), b.y(), p.x(), p.y()) < 0)
            return false;
    }
    return true;
}

struct BruteForce {
    GlobalId first = -1; // the smallest containing index
    int count = 0;
};

BruteForce bruteForce(const Mesh& mesh, const Vec3& p) {
    BruteForce result;
    for (GlobalId c = 0; c < mesh.numCells(); ++c) {
        if (hexContains(mesh, c, p)) {
            if (result.count++ == 0)
                result.first = c;
        }
    }
    return result;
}

struct TestPoint {
    Vec3 p;
    bool inside; // known to be in the closed mesh without any point-in-cell test
};

std::vector<TestPoint> testPoints(const Mesh& mesh, int count, std::uint64_t seed) {
    std::mt19937_64 random(seed);
    std::uniform_real_distribution<Real> unit(0.0, 1.0);
    const Real radius = mesh.wallRadius();
    const Real z0 = mesh.layerZ().front(), length = mesh.layerZ().back();
    // Inscribed circle of the wall polygon (4·core_cells sides, from the wall patch size).
    const auto sides = static_cast<Real>(mesh.patchRange(Patch::wall).count / mesh.numLayers());
    const Real apothem = radius * std::cos(constants::pi / sides);
    const auto on_wall = [&](const Vec3& p) { // wall nodes are on the circle
        return std::abs(std::hypot(p.x(), p.y()) - radius) < 1e-12 * radius;
    };
    const auto pick = [&](std::size_t n) {
        return static_cast<std::size_t>(std::min<Real>(unit(random) * n, n - 1));
    };
    const auto random_z = [&]() {
        if (unit(random) < 0.3) // exactly on a layer boundary, the end planes included
            return mesh.layerZ()[pick(mesh.layerZ().size())];
        return -0.02 * length + 1.04 * length * unit(random); // some outside the z range
    };
    std::vector<TestPoint> points;
    points.reserve(static_cast<std::size_t>(count));
    while (static_cast<int>(points.size()) < count) {
        const Real kind = unit(random);
        Vec3 p;
        bool inside_section = false;
        if (kind < 0.35) { // anywhere in a box around the tube: inside and outside
            p = Vec3(radius * (2.2 * unit(random) - 1.1), radius * (2.2 * unit(random) - 1.1),
                     random_z());
            inside_section = std::hypot(p.x(), p.y()) < apothem * (1 - 1e-9);
        } else if (kind < 0.55) { // a mesh vertex, shared by up to 8 cells
            p = mesh.points()[pick(mesh.points().size())];
            inside_section = true;
        } else if (kind < 0.8) { // on a face or an edge: vertex combinations
            const std::size_t face = pick(static_cast<std::size_t>(mesh.numFaces()));
            const auto corner = [&](int i) {
                return mesh.points()[static_cast<std::size_t>(
                    mesh.faceVertices()[4 * face + static_cast<std::size_t>(i)])];
            };
            const Vec3& a = corner(0);
            const Vec3& b = corner(1);
            const Real t = unit(random) < 0.5 ? 0.5 : unit(random);
            p = a + t * (b - a);
            if (unit(random) < 0.5)
                p.z() = random_z();
            // Rounding may put a point of a wall edge just outside; any other edge is inside.
            inside_section = !(on_wall(a) && on_wall(b));
        } else { // a face or cell centre, and the face centre moved onto a layer boundary
            const std::size_t face = pick(static_cast<std::size_t>(mesh.numFaces()));
            const bool cell_centre = unit(random) < 0.5;
            p = cell_centre ? mesh.cellCentres()[pick(static_cast<std::size_t>(mesh.numCells()))]
                            : mesh.faceCentres()[face];
            if (unit(random) < 0.5)
                p.z() = mesh.layerZ()[pick(mesh.layerZ().size())];
            inside_section = cell_centre || mesh.isInternal(static_cast<GlobalId>(face)) ||
                             mesh.patchOf(static_cast<GlobalId>(face)) != Patch::wall;
        }
        points.push_back({p, inside_section && p.z() >= z0 && p.z() <= length});
    }
    return points;
}

void checkAgainstBruteForce(const Mesh& mesh, int count, std::uint64_t seed) {
    int outside = 0, shared = 0, known_inside = 0;
    for (const auto& [p, inside] : testPoints(mesh, count, seed)) {
        const BruteForce expected = bruteForce(mesh, p);
        const GlobalId found = mesh.locate(p);
        ASSERT_EQ(found, expected.first) << "p = " << p.transpose();
        if (inside) { // never lost inside the mesh, on shared faces and edges included
            ASSERT_GE(found, 0) << "p = " << p.transpose();
            ++known_inside;
        }
        outside += expected.count == 0;
        shared += expected.count > 1;
    }
    // The sample really contains outside points and points touching several cells.
    EXPECT_GT(outside, count / 20);
    EXPECT_GT(shared, count / 5);
    EXPECT_GT(known_inside, count / 2);
}

} // namespace

TEST(Locate, AgreesWithBruteForceOnTube4k) {
    checkAgainstBruteForce(buildOGrid(stock::tube4k()), 100000, 1);
}

TEST(Locate, AgreesWithBruteForceOnGradedTube) {
    checkAgainstBruteForce(buildOGrid(stock::gradedTube()), 30000, 2);
}

TEST(Locate, AgreesWithBruteForceOnTube32k) {
    // Brute force over 32 000 cells per point: fewer points, the same kinds.
    checkAgainstBruteForce(buildOGrid(stock::tube32k()), 3000, 3);
}

TEST(Locate, TieRuleOnSharedVerticesAndLayerBoundaries) {
    const Mesh mesh = buildOGrid(stock::tube4k());
    // The tube axis is a core vertex shared by 4 quads; on an inner layer boundary 8 cells touch
    // it, and the smallest index is in the layer below.
    const GlobalId below = mesh.locate(Vec3(0.0, 0.0, mesh.layerZ()[1]));
    EXPECT_EQ(mesh.layerOf(below), 0);
    EXPECT_EQ(mesh.locate(Vec3(0.0, 0.0, mesh.layerZ()[0])), below); // inlet plane: layer 0
    EXPECT_EQ(mesh.layerOf(mesh.locate(Vec3(0.0, 0.0, mesh.layerZ().back()))),
              mesh.numLayers() - 1);
    EXPECT_EQ(mesh.locate(Vec3(0.0, 0.0, -1e-12)), -1);
    EXPECT_EQ(mesh.locate(Vec3(0.0, 0.0, mesh.layerZ().back() * (1 + 1e-12))), -1);
    EXPECT_EQ(mesh.locate(Vec3(std::nan(""), 0.0, 0.1)), -1);
}

TEST(LocateNearest, OverhangingPointsGoToTheNearestWallCell) {
    const Mesh mesh = buildOGrid(stock::tube4k());
    const Real radius = mesh.wallRadius();
    const PatchRange wall = mesh.patchRange(Patch::wall);
    std::mt19937_64 random(7);
    std::uniform_real_distribution<Real> unit(0.0, 1.0);
    int tested = 0;
    for (GlobalId f = wall.start; f < wall.start + wall.count; ++f) {
        const auto face = static_cast<std::size_t>(f);
        const GlobalId cell = mesh.owner()[face];
        const Vec3& a = mesh.points()[static_cast<std::size_t>(mesh.faceVertices()[4 * face])];
        const Vec3& b = mesh.points()[static_cast<std::size_t>(mesh.faceVertices()[4 * face + 1])];
        const Real angle_a = std::atan2(a.y(), a.x());
        Real span = std::atan2(b.y(), b.x()) - angle_a;
        if (span < 0)
            span += 2 * constants::pi;
        const int layer = mesh.layerOf(cell);
        for (int trial = 0; trial < 20; ++trial) {
            // Within the wall edge's angular span (the nearest-edge regions outside a regular
            // polygon are bounded by the rays through its vertices), between polygon and circle.
            const Real angle = angle_a + span * (0.01 + 0.98 * unit(random));
            const Vec3 direction(std::cos(angle), std::sin(angle), 0.0);
            const Vec3 normal = Vec3((a + b).x(), (a + b).y(), 0.0).normalized();
            const Real to_edge =
                0.5 * (a + b).head<2>().dot(normal.head<2>()) / direction.dot(normal);
            const Real r =
                trial == 0 ? radius : to_edge + (radius - to_edge) * (0.05 + 0.95 * unit(random));
            const Real z =
                trial == 1 ? mesh.layerZ()[static_cast<std::size_t>(layer)]
                           : a.z() + (mesh.layerZ()[static_cast<std::size_t>(layer) + 1] - a.z()) *
                                         unit(random);
            const Vec3 p(r * direction.x(), r * direction.y(), z);
            ASSERT_EQ(mesh.locate(p), -1) << "not overhanging: " << p.transpose();
            const GlobalId nearest = mesh.locateNearest(p);
            // On a layer boundary the point belongs to the layer below (the tie rule).
            const GlobalId expected = z == a.z() && layer > 0 ? cell - mesh.cellsPerLayer() : cell;
            ASSERT_EQ(nearest, expected) << "p = " << p.transpose();
            ++tested;
        }
    }
    EXPECT_EQ(tested, 20 * wall.count);
    // Inside the polygon locateNearest is locate; beyond the circle or the ends it is -1.
    const Vec3 inside(0.3 * radius, -0.2 * radius, 0.2);
    EXPECT_EQ(mesh.locateNearest(inside), mesh.locate(inside));
    EXPECT_GE(mesh.locate(inside), 0);
    EXPECT_EQ(mesh.locateNearest(Vec3(radius * (1 + 1e-9), 0.0, 0.2)), -1);
    EXPECT_EQ(mesh.locateNearest(Vec3(radius * std::cos(0.1), radius * std::sin(0.1), -1e-9)), -1);
    // On the circle at the end planes: the wall cell of the first and last layer.
    const Vec3 at_inlet(radius * std::cos(0.1), radius * std::sin(0.1), 0.0);
    EXPECT_EQ(mesh.layerOf(mesh.locateNearest(at_inlet)), 0);
    const Vec3 at_outlet(radius * std::cos(0.1), radius * std::sin(0.1), mesh.layerZ().back());
    EXPECT_EQ(mesh.layerOf(mesh.locateNearest(at_outlet)), mesh.numLayers() - 1);
}

TEST(Locate, PointsAHairFromAnEdgeAgreeWithBruteForce) {
    // Most points are found in a raster of pixels that one quad holds strictly, the rest by
    // testing quads: a point a few roundings off a shared edge must still get its own cell,
    // whichever side of the edge it lies on.
    const Mesh mesh = buildOGrid(stock::tube4k());
    std::mt19937_64 random(7);
    std::uniform_real_distribution<Real> unit(0.0, 1.0);
    const Real z = 0.5 * (mesh.layerZ()[0] + mesh.layerZ()[1]);
    int checked = 0;
    for (GlobalId face = 0; face < mesh.numInternalFaces() && checked < 4000; face += 7) {
        const auto corner = [&](int i) {
            return mesh.points()[static_cast<std::size_t>(
                mesh.faceVertices()[4 * static_cast<std::size_t>(face) +
                                    static_cast<std::size_t>(i)])];
        };
        Vec3 a = corner(0), b = corner(1);
        if (std::abs(a.z() - b.z()) > 0) // an axial edge of a lateral face: take the next pair
            b = corner(3);
        if (std::abs(a.z() - b.z()) > 0 || (a - b).norm() == 0)
            continue;
        const Vec3 along = b - a;
        const Vec3 normal = Vec3(-along.y(), along.x(), 0).normalized();
        for (const Real offset : {-1e-9, -1e-14, -1e-16, 1e-16, 1e-14, 1e-9}) {
            const Vec3 p = a + unit(random) * along + offset * normal;
            const Vec3 q(p.x(), p.y(), z);
            ASSERT_EQ(mesh.locate(q), bruteForce(mesh, q).first) << "p = " << q.transpose();
            ++checked;
        }
    }
    EXPECT_GT(checked, 1000);
}
