// Mesh construction: validation of the extruded hexahedral input, face matching by sorted
// vertex keys, finite-volume geometry (OpenFOAM's decompositions), the cell graph, and the
// cross-section structures used by point location.

#include "mesh/mesh.hpp"

#include "core/error.hpp"
#include "mesh/predicates.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <tuple>

namespace tubebed::mesh {
namespace {

// Outward faces of a VTK hexahedron: bottom, top, then the four sides; side s (2..5) stands on
// the bottom edge (s − 2, s − 1 mod 4).
constexpr int hex_faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                 {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
constexpr int bottom_face = 0, top_face = 1;

template <typename... Parts>
[[noreturn]] void invalid(const Parts&... parts) {
    std::ostringstream message;
    message << "invalid mesh: ";
    (message << ... << parts);
    throw InputError(message.str());
}

inline std::size_t idx(GlobalId i) {
    return static_cast<std::size_t>(i);
}

// The column (or row) of a grid of n steps from lo holding coordinate v, clamped to the grid.
int gridIndex(double v, double lo, double step, int n) {
    return std::clamp(static_cast<int>(std::floor((v - lo) / step)), 0, n - 1);
}

// Bounding box {x0, x1, y0, y1} of a quad's four corners.
template <typename Corner>
std::array<double, 4> quadBox(const Corner* corner) {
    std::array<double, 4> box = {corner[0].x, corner[0].x, corner[0].y, corner[0].y};
    for (int i = 1; i < 4; ++i) {
        box[0] = std::min(box[0], corner[i].x), box[1] = std::max(box[1], corner[i].x);
        box[2] = std::min(box[2], corner[i].y), box[3] = std::max(box[3], corner[i].y);
    }
    return box;
}

} // namespace

std::string_view patchName(Patch patch) {
    switch (patch) {
    case Patch::inlet:
        return "inlet";
    case Patch::outlet:
        return "outlet";
    case Patch::wall:
        return "wall";
    }
    return "unknown";
}

Mesh::Mesh(std::vector<Vec3> points, std::vector<GlobalId> cell_vertices, GlobalId cells_per_layer,
           std::vector<Real> layer_z)
    : points_(std::move(points)), cell_vertices_(std::move(cell_vertices)),
      cells_per_layer_(cells_per_layer), layer_z_(std::move(layer_z)) {
    if (cell_vertices_.empty() || cell_vertices_.size() % 8 != 0)
        invalid("the connectivity has ", cell_vertices_.size(),
                " entries, not a positive multiple of 8");
    const auto cells = static_cast<GlobalId>(cell_vertices_.size() / 8);
    if (cells_per_layer_ <= 0 || cells % cells_per_layer_ != 0)
        invalid(cells, " cells are not whole layers of ", cells_per_layer_);
    if (static_cast<GlobalId>(layer_z_.size()) != cells / cells_per_layer_ + 1)
        invalid(cells / cells_per_layer_, " layers need ", cells / cells_per_layer_ + 1,
                " layer boundaries, got ", layer_z_.size());
    for (std::size_t k = 1; k < layer_z_.size(); ++k)
        if (!(layer_z_[k] > layer_z_[k - 1]))
            invalid("layer boundaries are not increasing at ", k);
    const auto num_points = static_cast<GlobalId>(points_.size());
    for (std::size_t i = 0; i < cell_vertices_.size(); ++i)
        if (cell_vertices_[i] < 0 || cell_vertices_[i] >= num_points)
            invalid("cell ", i / 8, " refers to point ", cell_vertices_[i], " of ", num_points);

    buildSection();
    buildFaces();
    computeGeometry();
    buildAdjacency();
}

Patch Mesh::patchOf(GlobalId boundary_face) const {
    for (int p = 0; p < num_patches; ++p) {
        const PatchRange range = patch_ranges_[static_cast<std::size_t>(p)];
        if (boundary_face >= range.start && boundary_face < range.start + range.count)
            return static_cast<Patch>(p);
    }
    throw InternalError("face " + std::to_string(boundary_face) + " is not a boundary face");
}

// Layer 0 defines the cross-section; every other layer must repeat it between its boundaries.
void Mesh::buildSection() {
    const GlobalId cells = static_cast<GlobalId>(cell_vertices_.size() / 8);
    const int layers = static_cast<int>(layer_z_.size()) - 1;
    section_corners_.resize(idx(4 * cells_per_layer_));
    section_lo_ = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
    section_hi_ = {std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()};
    for (GlobalId q = 0; q < cells_per_layer_; ++q) {
        for (int i = 0; i < 4; ++i) {
            const Vec3& p = points_[idx(cell_vertices_[idx(8 * q + i)])];
            section_corners_[idx(4 * q + i)] = {p.x(), p.y()};
            section_lo_ = {std::min(section_lo_.x, p.x()), std::min(section_lo_.y, p.y())};
            section_hi_ = {std::max(section_hi_.x, p.x()), std::max(section_hi_.y, p.y())};
        }
    }
    const double extent = std::max(section_hi_.x - section_lo_.x, section_hi_.y - section_lo_.y);
    double min_thickness = std::numeric_limits<double>::max();
    for (int k = 0; k < layers; ++k)
        min_thickness = std::min(min_thickness, layer_z_[idx(k + 1)] - layer_z_[idx(k)]);
    // Files from other tools may carry rounding in repeated coordinates.
    const double xy_tolerance = 1e-9 * extent, z_tolerance = 1e-9 * min_thickness;
    for (GlobalId c = 0; c < cells; ++c) {
        const int layer = static_cast<int>(c / cells_per_layer_);
        const GlobalId q = c % cells_per_layer_;
        for (int i = 0; i < 8; ++i) {
            const Vec3& p = points_[idx(cell_vertices_[idx(8 * c + i)])];
            const Point2& corner = section_corners_[idx(4 * q + i % 4)];
            const double z = layer_z_[idx(layer + (i < 4 ? 0 : 1))];
            if (std::abs(p.x() - corner.x) > xy_tolerance ||
                std::abs(p.y() - corner.y) > xy_tolerance || std::abs(p.z() - z) > z_tolerance)
                invalid("cell ", c, " vertex ", i, " is not the extrusion of cell ", q,
                        " of layer 0 to z = ", z);
        }
    }
    for (GlobalId q = 0; q < cells_per_layer_; ++q) {
        for (int i = 0; i < 4; ++i) {
            const Point2& a = section_corners_[idx(4 * q + i)];
            const Point2& b = section_corners_[idx(4 * q + (i + 1) % 4)];
            const Point2& c = section_corners_[idx(4 * q + (i + 2) % 4)];
            if (orient2d(a.x, a.y, b.x, b.y, c.x, c.y) <= 0)
                invalid("cell ", q, " is not a strictly convex quad counter-clockwise from +z");
        }
    }

    // Bucket grid: about four buckets per quad, so that a bucket's list holds one or two quads
    // (at one per bucket the overlapping bounding boxes left four to test). A quad goes into
    // every bucket its bounding box touches, with the same monotone coordinate→bucket map as the
    // queries, so a point inside a quad always finds it in its own bucket.
    grid_nx_ = grid_ny_ = std::max(
        1, static_cast<int>(std::ceil(2.0 * std::sqrt(static_cast<double>(cells_per_layer_)))));
    grid_dx_ = std::max(section_hi_.x - section_lo_.x, extent * 1e-12) / grid_nx_;
    grid_dy_ = std::max(section_hi_.y - section_lo_.y, extent * 1e-12) / grid_ny_;
    const auto bucket_x = [this](double x) {
        return gridIndex(x, section_lo_.x, grid_dx_, grid_nx_);
    };
    const auto bucket_y = [this](double y) {
        return gridIndex(y, section_lo_.y, grid_dy_, grid_ny_);
    };
    const std::size_t buckets = static_cast<std::size_t>(grid_nx_) * grid_ny_;
    std::vector<std::array<int, 4>> quad_buckets(idx(cells_per_layer_)); // x0, x1, y0, y1
    bucket_offsets_.assign(buckets + 1, 0);
    for (GlobalId q = 0; q < cells_per_layer_; ++q) {
        const auto [x0, x1, y0, y1] = quadBox(&section_corners_[idx(4 * q)]);
        quad_buckets[idx(q)] = {bucket_x(x0), bucket_x(x1), bucket_y(y0), bucket_y(y1)};
        for (int by = bucket_y(y0); by <= bucket_y(y1); ++by)
            for (int bx = bucket_x(x0); bx <= bucket_x(x1); ++bx)
                ++bucket_offsets_[static_cast<std::size_t>(by) * grid_nx_ + bx + 1];
    }
    for (std::size_t b = 0; b < buckets; ++b)
        bucket_offsets_[b + 1] += bucket_offsets_[b];
    bucket_cells_.resize(static_cast<std::size_t>(bucket_offsets_.back()));
    std::vector<std::int32_t> fill(bucket_offsets_.begin(), bucket_offsets_.end() - 1);
    for (GlobalId q = 0; q < cells_per_layer_; ++q) { // ascending q: lists come out sorted
        const auto& range = quad_buckets[idx(q)];
        for (int by = range[2]; by <= range[3]; ++by)
            for (int bx = range[0]; bx <= range[1]; ++bx)
                bucket_cells_[static_cast<std::size_t>(
                    fill[static_cast<std::size_t>(by) * grid_nx_ + bx]++)] =
                    static_cast<std::int32_t>(q);
    }
    buildSectionRaster();
}

void Mesh::buildSectionRaster() {
    // About 24 pixels across a quad: on tube-32k's section 88 % of points spread evenly over it
    // fall in a pixel that one quad holds, one table read instead of a bucket's quad tests (the
    // void fraction locates 48 points per particle and fluid step: jobs/bench/README.md).
    // At most 1024² pixels (4 MB, built in well under a second): finer cross-sections than
    // about 1800 quads get fewer pixels per quad and more points go to the buckets.
    raster_n_ = std::clamp(
        static_cast<int>(std::ceil(24.0 * std::sqrt(static_cast<double>(cells_per_layer_)))), 1,
        1024);
    raster_dx_ = grid_dx_ * grid_nx_ / raster_n_;
    raster_dy_ = grid_dy_ * grid_ny_ / raster_n_;
    raster_cells_.assign(static_cast<std::size_t>(raster_n_) * raster_n_, -1);
    // A query's pixel index is rounded: a pixel is claimed only if it holds with this margin
    // (a millionth of a pixel, far above the rounding of the index, far below a quad).
    const double margin_x = 1e-6 * raster_dx_, margin_y = 1e-6 * raster_dy_;
    const auto pixel_x = [this](double x) {
        return gridIndex(x, section_lo_.x, raster_dx_, raster_n_);
    };
    const auto pixel_y = [this](double y) {
        return gridIndex(y, section_lo_.y, raster_dy_, raster_n_);
    };
    for (GlobalId q = 0; q < cells_per_layer_; ++q) {
        const auto [x0, x1, y0, y1] = quadBox(&section_corners_[idx(4 * q)]);
        for (int py = pixel_y(y0); py <= pixel_y(y1); ++py) {
            const double lo_y = section_lo_.y + py * raster_dy_ - margin_y;
            const double hi_y = section_lo_.y + (py + 1) * raster_dy_ + margin_y;
            for (int px = pixel_x(x0); px <= pixel_x(x1); ++px) {
                const double lo_x = section_lo_.x + px * raster_dx_ - margin_x;
                const double hi_x = section_lo_.x + (px + 1) * raster_dx_ + margin_x;
                // The quads are strictly convex: four corners strictly inside put the whole
                // pixel strictly inside, where no other quad of the section reaches.
                if (sectionQuadHoldsStrictly(q, lo_x, lo_y) &&
                    sectionQuadHoldsStrictly(q, hi_x, lo_y) &&
                    sectionQuadHoldsStrictly(q, lo_x, hi_y) &&
                    sectionQuadHoldsStrictly(q, hi_x, hi_y))
                    raster_cells_[static_cast<std::size_t>(py) * raster_n_ + px] =
                        static_cast<std::int32_t>(q);
            }
        }
    }
}

void Mesh::buildFaces() {
    struct HalfFace {
        std::array<GlobalId, 4> key; // sorted vertex ids
        GlobalId cell;
        int local;
    };
    const GlobalId cells = static_cast<GlobalId>(cell_vertices_.size() / 8);
    const int last_layer = static_cast<int>(layer_z_.size()) - 2;
    std::vector<HalfFace> half_faces;
    half_faces.reserve(idx(6 * cells));
    for (GlobalId c = 0; c < cells; ++c) {
        for (int f = 0; f < 6; ++f) {
            HalfFace half{{}, c, f};
            for (int i = 0; i < 4; ++i)
                half.key[static_cast<std::size_t>(i)] =
                    cell_vertices_[idx(8 * c + hex_faces[f][i])];
            std::sort(half.key.begin(), half.key.end());
            half_faces.push_back(half);
        }
    }
    std::sort(half_faces.begin(), half_faces.end(), [](const HalfFace& a, const HalfFace& b) {
        return std::tie(a.key, a.cell, a.local) < std::tie(b.key, b.cell, b.local);
    });

    struct FaceRecord {
        GlobalId owner, neighbour; // neighbour −1 on the boundary
        int patch, local;
    };
    std::vector<FaceRecord> internal, boundary;
    for (std::size_t i = 0; i < half_faces.size();) {
        std::size_t j = i + 1;
        while (j < half_faces.size() && half_faces[j].key == half_faces[i].key)
            ++j;
        const HalfFace& first = half_faces[i];
        if (j - i > 2)
            invalid("a face of cell ", first.cell, " is shared by ", j - i, " cells");
        if (j - i == 2) {
            if (half_faces[i + 1].cell == first.cell)
                invalid("cell ", first.cell, " has two identical faces");
            internal.push_back({first.cell, half_faces[i + 1].cell, -1, first.local});
        } else {
            const int layer = static_cast<int>(first.cell / cells_per_layer_);
            Patch patch = Patch::wall;
            if (first.local == bottom_face || first.local == top_face) {
                const bool at_end = first.local == bottom_face ? layer == 0 : layer == last_layer;
                if (!at_end)
                    invalid("cell ", first.cell, " has no neighbour across its ",
                            first.local == bottom_face ? "bottom" : "top", " face");
                patch = first.local == bottom_face ? Patch::inlet : Patch::outlet;
            }
            boundary.push_back({first.cell, -1, static_cast<int>(patch), first.local});
        }
        i = j;
    }
    // Half-faces sort by cell within a key, so the first of a pair is the owner (lower index).
    std::sort(internal.begin(), internal.end(), [](const FaceRecord& a, const FaceRecord& b) {
        return std::tie(a.owner, a.neighbour) < std::tie(b.owner, b.neighbour);
    });
    for (std::size_t f = 1; f < internal.size(); ++f)
        if (internal[f].owner == internal[f - 1].owner &&
            internal[f].neighbour == internal[f - 1].neighbour)
            invalid("cells ", internal[f].owner, " and ", internal[f].neighbour,
                    " share more than one face");
    std::sort(boundary.begin(), boundary.end(), [](const FaceRecord& a, const FaceRecord& b) {
        return std::tie(a.patch, a.owner, a.local) < std::tie(b.patch, b.owner, b.local);
    });

    const std::size_t faces = internal.size() + boundary.size();
    owner_.resize(faces);
    neighbour_.resize(internal.size());
    face_vertices_.resize(4 * faces);
    const auto store = [this](std::size_t face, const FaceRecord& record) {
        owner_[face] = record.owner;
        for (int i = 0; i < 4; ++i)
            face_vertices_[4 * face + static_cast<std::size_t>(i)] =
                cell_vertices_[idx(8 * record.owner + hex_faces[record.local][i])];
    };
    for (std::size_t f = 0; f < internal.size(); ++f) {
        store(f, internal[f]);
        neighbour_[f] = internal[f].neighbour;
    }
    patch_ranges_ = {};
    for (std::size_t b = 0; b < boundary.size(); ++b) {
        const std::size_t face = internal.size() + b;
        store(face, boundary[b]);
        PatchRange& range = patch_ranges_[static_cast<std::size_t>(boundary[b].patch)];
        if (range.count == 0)
            range.start = static_cast<GlobalId>(face);
        ++range.count;
        if (boundary[b].patch == static_cast<int>(Patch::wall) &&
            boundary[b].owner < cells_per_layer_) {
            const GlobalId q = boundary[b].owner;
            const int edge = boundary[b].local - 2;
            wall_edges_.push_back({q, section_corners_[idx(4 * q + edge)],
                                   section_corners_[idx(4 * q + (edge + 1) % 4)]});
        }
    }
    // Empty patches still get a well-defined start.
    GlobalId next = static_cast<GlobalId>(internal.size());
    for (auto& range : patch_ranges_) {
        if (range.count == 0)
            range.start = next;
        next = range.start + range.count;
    }
    wall_radius_ = 0.0;
    for (const WallEdge& edge : wall_edges_)
        wall_radius_ = std::max(
            {wall_radius_, std::hypot(edge.a.x, edge.a.y), std::hypot(edge.b.x, edge.b.y)});
}

// Face centre and area vector as OpenFOAM: triangles from each edge to the vertex average; the
// area-weighted triangle centroids give the exact centroid of a planar face. Cell volume and
// centre from pyramids on each face with apex at the vertex average: exact for planar faces.
void Mesh::computeGeometry() {
    const GlobalId cells = numCells();
    const std::size_t faces = owner_.size();
    face_centres_.resize(faces);
    face_areas_.resize(faces);
    for (std::size_t f = 0; f < faces; ++f) {
        std::array<Vec3, 4> corner;
        Vec3 average = Vec3::Zero();
        for (int i = 0; i < 4; ++i) {
            corner[static_cast<std::size_t>(i)] =
                points_[idx(face_vertices_[4 * f + static_cast<std::size_t>(i)])];
            average += corner[static_cast<std::size_t>(i)];
        }
        average *= 0.25;
        Vec3 sum_normal = Vec3::Zero(), sum_weighted_centre = Vec3::Zero();
        Real sum_area = 0.0;
        for (std::size_t i = 0; i < 4; ++i) {
            const Vec3& a = corner[i];
            const Vec3& b = corner[(i + 1) % 4];
            const Vec3 normal = (b - a).cross(average - a);
            const Real area = normal.norm();
            sum_normal += normal;
            sum_area += area;
            sum_weighted_centre += area * (a + b + average);
        }
        face_areas_[f] = 0.5 * sum_normal;
        face_centres_[f] = sum_area > 0.0 ? Vec3(sum_weighted_centre / (3.0 * sum_area)) : average;
    }

    std::vector<Vec3> apex(idx(cells), Vec3::Zero());
    cell_lo_.assign(idx(cells), Vec3::Constant(std::numeric_limits<Real>::max()));
    cell_hi_.assign(idx(cells), Vec3::Constant(std::numeric_limits<Real>::lowest()));
    for (GlobalId c = 0; c < cells; ++c) {
        for (int i = 0; i < 8; ++i) {
            const Vec3& p = points_[idx(cell_vertices_[idx(8 * c + i)])];
            apex[idx(c)] += p;
            cell_lo_[idx(c)] = cell_lo_[idx(c)].cwiseMin(p);
            cell_hi_[idx(c)] = cell_hi_[idx(c)].cwiseMax(p);
        }
        apex[idx(c)] /= 8.0;
    }
    std::vector<Real> triple_volume(idx(cells), 0.0);
    std::vector<Vec3> moment(idx(cells), Vec3::Zero());
    const auto add_pyramid = [&](GlobalId cell, std::size_t face, Real orientation) {
        const Vec3& top = apex[idx(cell)];
        const Real volume3 = orientation * face_areas_[face].dot(face_centres_[face] - top);
        triple_volume[idx(cell)] += volume3;
        moment[idx(cell)] += volume3 * (0.75 * face_centres_[face] + 0.25 * top);
    };
    for (std::size_t f = 0; f < faces; ++f) {
        add_pyramid(owner_[f], f, 1.0);
        if (f < neighbour_.size())
            add_pyramid(neighbour_[f], f, -1.0);
    }
    volumes_.resize(idx(cells));
    cell_centres_.resize(idx(cells));
    for (GlobalId c = 0; c < cells; ++c) {
        if (!(triple_volume[idx(c)] > 0.0))
            invalid("cell ", c, " has non-positive volume ", triple_volume[idx(c)] / 3.0,
                    " (vertex order not VTK_HEXAHEDRON?)");
        volumes_[idx(c)] = triple_volume[idx(c)] / 3.0;
        cell_centres_[idx(c)] = moment[idx(c)] / triple_volume[idx(c)];
    }

    face_weights_.assign(faces, 1.0);
    for (std::size_t f = 0; f < neighbour_.size(); ++f) {
        const Vec3& area = face_areas_[f];
        const Real owner_distance =
            std::abs(area.dot(face_centres_[f] - cell_centres_[idx(owner_[f])]));
        const Real neighbour_distance =
            std::abs(area.dot(cell_centres_[idx(neighbour_[f])] - face_centres_[f]));
        face_weights_[f] = neighbour_distance / (owner_distance + neighbour_distance);
    }
}

void Mesh::buildAdjacency() {
    const GlobalId cells = numCells();
    adjacency_offsets_.assign(idx(cells) + 1, 0);
    for (std::size_t f = 0; f < neighbour_.size(); ++f) {
        ++adjacency_offsets_[idx(owner_[f]) + 1];
        ++adjacency_offsets_[idx(neighbour_[f]) + 1];
    }
    for (GlobalId c = 0; c < cells; ++c)
        adjacency_offsets_[idx(c) + 1] += adjacency_offsets_[idx(c)];
    adjacency_.resize(idx(adjacency_offsets_.back()));
    std::vector<std::int64_t> fill(adjacency_offsets_.begin(), adjacency_offsets_.end() - 1);
    for (std::size_t f = 0; f < neighbour_.size(); ++f) {
        adjacency_[idx(fill[idx(owner_[f])]++)] = neighbour_[f];
        adjacency_[idx(fill[idx(neighbour_[f])]++)] = owner_[f];
    }
    for (GlobalId c = 0; c < cells; ++c)
        std::sort(adjacency_.begin() + adjacency_offsets_[idx(c)],
                  adjacency_.begin() + adjacency_offsets_[idx(c) + 1]);
}

int Mesh::layerContaining(double z) const {
    if (!(z >= layer_z_.front() && z <= layer_z_.back()))
        return -1;
    // Smallest k with z ≤ z_{k+1}: a point on an inner boundary belongs to the layer below.
    return static_cast<int>(std::lower_bound(layer_z_.begin() + 1, layer_z_.end(), z) -
                            (layer_z_.begin() + 1));
}

bool Mesh::sectionQuadContains(GlobalId section_cell, double x, double y) const {
    const Point2* corner = &section_corners_[idx(4 * section_cell)];
    for (int i = 0; i < 4; ++i) {
        const Point2& a = corner[i];
        const Point2& b = corner[(i + 1) % 4];
        if (orient2d(a.x, a.y, b.x, b.y, x, y) < 0)
            return false;
    }
    return true;
}

bool Mesh::sectionQuadHoldsStrictly(GlobalId section_cell, double x, double y) const {
    const Point2* corner = &section_corners_[idx(4 * section_cell)];
    for (int i = 0; i < 4; ++i) {
        const Point2& a = corner[i];
        const Point2& b = corner[(i + 1) % 4];
        if (orient2d(a.x, a.y, b.x, b.y, x, y) <= 0)
            return false;
    }
    return true;
}

GlobalId Mesh::locateInSection(double x, double y) const {
    if (!(x >= section_lo_.x && x <= section_hi_.x && y >= section_lo_.y && y <= section_hi_.y))
        return -1;
    const int px = std::min(static_cast<int>((x - section_lo_.x) / raster_dx_), raster_n_ - 1);
    const int py = std::min(static_cast<int>((y - section_lo_.y) / raster_dy_), raster_n_ - 1);
    const std::int32_t held = raster_cells_[static_cast<std::size_t>(py) * raster_n_ + px];
    return held >= 0 ? held : locateInBuckets(x, y);
}

GlobalId Mesh::locateInBuckets(double x, double y) const {
    const int bx = gridIndex(x, section_lo_.x, grid_dx_, grid_nx_);
    const int by = gridIndex(y, section_lo_.y, grid_dy_, grid_ny_);
    const std::size_t bucket = static_cast<std::size_t>(by) * grid_nx_ + bx;
    for (auto k = bucket_offsets_[bucket]; k < bucket_offsets_[bucket + 1]; ++k) {
        const GlobalId q = bucket_cells_[static_cast<std::size_t>(k)];
        if (sectionQuadContains(q, x, y))
            return q; // lists are ascending: the smallest containing index
    }
    return -1;
}

GlobalId Mesh::locate(const Vec3& p) const {
    const int layer = layerContaining(p.z());
    if (layer < 0)
        return -1;
    const GlobalId q = locateInSection(p.x(), p.y());
    return q < 0 ? -1 : layer * cells_per_layer_ + q;
}

GlobalId Mesh::locateNearest(const Vec3& p) const {
    const int layer = layerContaining(p.z());
    if (layer < 0)
        return -1;
    const GlobalId q = locateInSection(p.x(), p.y());
    if (q >= 0)
        return layer * cells_per_layer_ + q;
    const Real radius_limit = wall_radius_ * (1.0 + 1e-12);
    if (!(p.x() * p.x() + p.y() * p.y() <= radius_limit * radius_limit))
        return -1;
    GlobalId nearest = -1;
    double nearest_distance2 = std::numeric_limits<double>::max();
    for (const WallEdge& edge : wall_edges_) {
        const double ex = edge.b.x - edge.a.x, ey = edge.b.y - edge.a.y;
        const double t = std::clamp(
            ((p.x() - edge.a.x) * ex + (p.y() - edge.a.y) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
        const double dx = p.x() - (edge.a.x + t * ex), dy = p.y() - (edge.a.y + t * ey);
        const double distance2 = dx * dx + dy * dy;
        if (distance2 < nearest_distance2) {
            nearest_distance2 = distance2;
            nearest = edge.section_cell;
        }
    }
    return nearest < 0 ? -1 : layer * cells_per_layer_ + nearest;
}

// Definitions (as OpenFOAM's checkMesh, except where noted):
// - aspect ratio: with s = Σ_faces |S_f| componentwise, max(max(s)/min(s), (s_x+s_y+s_z)/6 /
//   V^(2/3)) — 1 for a cube;
// - non-orthogonality: angle between d = C_N − C_P and S_f, internal faces;
// - skewness: |C_f − x_i| / |d|, x_i the intersection of the line C_P→C_N with the face plane,
//   internal faces; on boundary faces d is the normal projection of C_f − C_P (OpenFOAM's
//   boundary definition). OpenFOAM normalises by the face extent instead of |d|.
MeshQuality Mesh::quality() const {
    MeshQuality result;
    result.cells = numCells();
    result.min_volume = *std::min_element(volumes_.begin(), volumes_.end());
    std::vector<Vec3> closed_sum(volumes_.size(), Vec3::Zero());
    for (std::size_t f = 0; f < owner_.size(); ++f) {
        const Vec3 magnitude = face_areas_[f].cwiseAbs();
        closed_sum[idx(owner_[f])] += magnitude;
        if (f < neighbour_.size())
            closed_sum[idx(neighbour_[f])] += magnitude;
    }
    for (std::size_t c = 0; c < volumes_.size(); ++c) {
        const Vec3& s = closed_sum[c];
        const Real ratio =
            std::max(s.maxCoeff() / s.minCoeff(), s.sum() / 6.0 / std::pow(volumes_[c], 2.0 / 3.0));
        result.max_aspect_ratio = std::max(result.max_aspect_ratio, ratio);
    }
    Real min_cos = 1.0;
    for (std::size_t f = 0; f < owner_.size(); ++f) {
        const Vec3& area = face_areas_[f];
        const Vec3& centre_p = cell_centres_[idx(owner_[f])];
        const Vec3 owner_to_face = face_centres_[f] - centre_p;
        Vec3 d;
        if (f < neighbour_.size()) {
            d = cell_centres_[idx(neighbour_[f])] - centre_p;
            min_cos = std::min(min_cos, d.dot(area) / (d.norm() * area.norm()));
        } else {
            d = area.dot(owner_to_face) / area.squaredNorm() * area;
        }
        const Vec3 intersection = centre_p + area.dot(owner_to_face) / area.dot(d) * d;
        result.max_skewness =
            std::max(result.max_skewness, (face_centres_[f] - intersection).norm() / d.norm());
    }
    result.max_non_orthogonality_deg =
        std::acos(std::clamp(min_cos, -1.0, 1.0)) * 180.0 / constants::pi;
    return result;
}

} // namespace tubebed::mesh
