// O-grid construction. Cross-section nodes: the (n+1)² core grid first, then m rings of 4n
// nodes (ring 1 next to the core, ring m on the wall), each ring counter-clockwise from the
// angle −45°. Ring 0 is the core boundary. Quads: the n² core quads (row by row), then the
// curved-block quads ring layer by ring layer, so the 4n wall quads come last. Points and cells
// are then stacked plane by plane and layer by layer.

#include "mesh/ogrid.hpp"

#include "core/error.hpp"

#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace tubebed::mesh {
namespace {

struct Point2 {
    double x = 0.0, y = 0.0;
};

Point2 operator+(Point2 a, Point2 b) {
    return {a.x + b.x, a.y + b.y};
}
Point2 operator-(Point2 a, Point2 b) {
    return {a.x - b.x, a.y - b.y};
}
Point2 operator*(double s, Point2 a) {
    return {s * a.x, s * a.y};
}

Point2 rotateQuarterTurns(Point2 p, int quarter_turns) {
    for (int k = 0; k < quarter_turns; ++k)
        p = {-p.y, p.x};
    return p;
}

void require(bool condition, const std::string& message) {
    if (!condition)
        throw InputError("mesh spec: " + message);
}

void validate(const OGridSpec& spec) {
    require(spec.diameter > 0.0, "diameter must be positive");
    require(spec.length > 0.0, "length must be positive");
    require(spec.core_cells >= 1, "core_cells must be at least 1");
    require(spec.radial_cells >= 1, "radial_cells must be at least 1");
    require(spec.axial_layers >= 1, "axial_layers must be at least 1");
    require(spec.radial_grading > 0.0, "radial_grading must be positive");
    // The core corners (distance √2·f·R from the axis) must stay inside the circle.
    require(spec.core_fraction > 0.0 && spec.core_fraction * std::sqrt(2.0) < 1.0,
            "core_fraction must lie in (0, 1/√2)");
    require(spec.core_bow >= 0.0 && spec.core_bow <= 1.0, "core_bow must lie in [0, 1]");
}

// Side k of the core boundary (0: x > 0, 1: y > 0, 2: x < 0, 3: y < 0) at parameter t in
// [−1, 1], counter-clockwise: the straight edge blended toward the circle through the corners,
// with the same angular spacing as the wall nodes.
Point2 coreBoundaryPoint(const OGridSpec& spec, int side, double t) {
    const double half_width = spec.core_fraction * 0.5 * spec.diameter;
    const double angle = 0.25 * constants::pi * t;
    const Point2 straight{half_width, half_width * t};
    const Point2 circle{std::sqrt(2.0) * half_width * std::cos(angle),
                        std::sqrt(2.0) * half_width * std::sin(angle)};
    return rotateQuarterTurns((1.0 - spec.core_bow) * straight + spec.core_bow * circle, side);
}

Point2 wallPoint(const OGridSpec& spec, int side, double t) {
    const double angle = 0.25 * constants::pi * t + 0.5 * constants::pi * side;
    const double radius = 0.5 * spec.diameter;
    return {radius * std::cos(angle), radius * std::sin(angle)};
}

// Radial node positions s_0 = 0 < … < s_m = 1 with geometric sizes, last/first = grading.
std::vector<double> radialFractions(int cells, double grading) {
    std::vector<double> sizes(static_cast<std::size_t>(cells), 1.0);
    if (cells > 1) {
        const double ratio = std::pow(grading, 1.0 / (cells - 1));
        for (int k = 1; k < cells; ++k)
            sizes[static_cast<std::size_t>(k)] = sizes[static_cast<std::size_t>(k - 1)] * ratio;
    }
    double total = 0.0;
    for (double size : sizes)
        total += size;
    std::vector<double> fractions(static_cast<std::size_t>(cells) + 1, 0.0);
    for (int k = 0; k < cells; ++k)
        fractions[static_cast<std::size_t>(k) + 1] =
            fractions[static_cast<std::size_t>(k)] + sizes[static_cast<std::size_t>(k)] / total;
    fractions.back() = 1.0;
    return fractions;
}

struct Section {
    std::vector<Point2> nodes;
    std::vector<std::array<GlobalId, 4>> quads; // counter-clockwise seen from +z
};

Section buildSection(const OGridSpec& spec) {
    const int n = spec.core_cells;
    const int m = spec.radial_cells;
    const int ring_size = 4 * n;
    const auto core_node = [n](int i, int j) { return static_cast<GlobalId>(j) * (n + 1) + i; };
    const auto ring_node = [&](int level, int s) -> GlobalId {
        s %= ring_size;
        if (level > 0)
            return static_cast<GlobalId>(n + 1) * (n + 1) +
                   static_cast<GlobalId>(level - 1) * ring_size + s;
        const int side = s / n, local = s % n;
        switch (side) {
        case 0:
            return core_node(n, local);
        case 1:
            return core_node(n - local, n);
        case 2:
            return core_node(0, n - local);
        default:
            return core_node(local, 0);
        }
    };
    const auto param = [n](int local) { return -1.0 + 2.0 * local / n; };

    Section section;
    section.nodes.resize(static_cast<std::size_t>((n + 1) * (n + 1) + m * ring_size));

    // Core: transfinite (Coons) interpolation of the four boundary curves; for straight edges
    // this is the uniform Cartesian grid.
    const Point2 corner00 = coreBoundaryPoint(spec, 3, -1.0);
    const Point2 corner10 = coreBoundaryPoint(spec, 0, -1.0);
    const Point2 corner11 = coreBoundaryPoint(spec, 1, -1.0);
    const Point2 corner01 = coreBoundaryPoint(spec, 2, -1.0);
    for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
            const double u = param(i), v = param(j);
            const double s = 0.5 * (u + 1.0), r = 0.5 * (v + 1.0);
            const Point2 bottom = coreBoundaryPoint(spec, 3, u);
            const Point2 top = coreBoundaryPoint(spec, 1, -u);
            const Point2 left = coreBoundaryPoint(spec, 2, -v);
            const Point2 right = coreBoundaryPoint(spec, 0, v);
            const Point2 bilinear = (1 - s) * (1 - r) * corner00 + s * (1 - r) * corner10 +
                                    s * r * corner11 + (1 - s) * r * corner01;
            section.nodes[static_cast<std::size_t>(core_node(i, j))] =
                (1 - s) * left + s * right + (1 - r) * bottom + r * top - bilinear;
        }
    }
    // Exact corners and edges (the interpolation reproduces them only to rounding).
    for (int s = 0; s < ring_size; ++s)
        section.nodes[static_cast<std::size_t>(ring_node(0, s))] =
            coreBoundaryPoint(spec, s / n, param(s % n));

    const std::vector<double> fractions = radialFractions(m, spec.radial_grading);
    for (int s = 0; s < ring_size; ++s) {
        const Point2 inner = coreBoundaryPoint(spec, s / n, param(s % n));
        const Point2 outer = wallPoint(spec, s / n, param(s % n));
        for (int level = 1; level < m; ++level)
            section.nodes[static_cast<std::size_t>(ring_node(level, s))] =
                inner + fractions[static_cast<std::size_t>(level)] * (outer - inner);
        section.nodes[static_cast<std::size_t>(ring_node(m, s))] = outer; // exactly on the circle
    }

    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
            section.quads.push_back({core_node(i, j), core_node(i + 1, j), core_node(i + 1, j + 1),
                                     core_node(i, j + 1)});
    for (int level = 0; level < m; ++level)
        for (int s = 0; s < ring_size; ++s)
            section.quads.push_back({ring_node(level, s), ring_node(level + 1, s),
                                     ring_node(level + 1, s + 1), ring_node(level, s + 1)});
    return section;
}

} // namespace

Mesh buildOGrid(const OGridSpec& spec) {
    validate(spec);
    const Section section = buildSection(spec);
    const auto nodes_per_plane = static_cast<GlobalId>(section.nodes.size());
    const auto cells_per_layer = static_cast<GlobalId>(section.quads.size());
    const int layers = spec.axial_layers;

    std::vector<Real> layer_z(static_cast<std::size_t>(layers) + 1);
    for (int k = 0; k <= layers; ++k)
        layer_z[static_cast<std::size_t>(k)] = spec.length * k / layers;
    layer_z.back() = spec.length;

    std::vector<Vec3> points;
    points.reserve(static_cast<std::size_t>(nodes_per_plane * (layers + 1)));
    for (int k = 0; k <= layers; ++k)
        for (const Point2& node : section.nodes)
            points.emplace_back(node.x, node.y, layer_z[static_cast<std::size_t>(k)]);

    std::vector<GlobalId> cell_vertices;
    cell_vertices.reserve(static_cast<std::size_t>(8 * cells_per_layer * layers));
    for (int k = 0; k < layers; ++k) {
        const GlobalId bottom = k * nodes_per_plane, top = (k + 1) * nodes_per_plane;
        for (const auto& quad : section.quads) {
            for (GlobalId node : quad)
                cell_vertices.push_back(bottom + node);
            for (GlobalId node : quad)
                cell_vertices.push_back(top + node);
        }
    }
    return Mesh(std::move(points), std::move(cell_vertices), cells_per_layer, std::move(layer_z));
}

} // namespace tubebed::mesh
