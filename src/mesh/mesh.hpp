#pragma once
// The fluid mesh: hexahedral cells extruded along z, replicated on every rank (the tube is
// small: tens of thousands of cells). Built from points, VTK hexahedron connectivity and the
// extrusion (cells per layer, layer boundaries); faces, patches and geometric factors are
// derived here. Storage is flat arrays per quantity (structure of arrays).
//
// Numbering: cell = layer · cellsPerLayer() + index in the cross-section, so an axial slab is a
// contiguous range of cells. Faces: internal faces first, ordered by (owner, neighbour) with
// owner < neighbour, then the boundary faces patch by patch (inlet, outlet, wall), each patch
// ordered by owner. The face area vector points out of the owner.
//
// Point location exploits the extrusion: z selects the layer, a background grid over the
// cross-section gives candidate quads, and an exact point-in-quad test decides.

#include "core/types.hpp"

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

namespace tubebed::mesh {

enum class Patch : int { inlet = 0, outlet = 1, wall = 2 };
inline constexpr int num_patches = 3;
std::string_view patchName(Patch patch);

// A patch is a contiguous range of the boundary faces.
struct PatchRange {
    GlobalId start = 0;
    GlobalId count = 0;
};

// Quality figures in the sense of OpenFOAM's checkMesh (definitions at Mesh::quality()).
struct MeshQuality {
    GlobalId cells = 0;
    Real min_volume = 0.0;
    Real max_aspect_ratio = 0.0;
    Real max_non_orthogonality_deg = 0.0;
    Real max_skewness = 0.0;
};

class Mesh {
public:
    // points: the vertices; cell_vertices: 8 point indices per cell in VTK_HEXAHEDRON order
    // (bottom quad counter-clockwise seen from +z, then the top quad above it);
    // layer_z: the num_layers + 1 increasing layer boundaries. Every cell of layer k must have
    // its bottom quad at layer_z[k], its top quad vertically above at layer_z[k + 1], and the
    // same cross-section as the cell with the same index in layer 0. Throws InputError if the
    // data are not such a mesh (the data may come from a file).
    Mesh(std::vector<Vec3> points, std::vector<GlobalId> cell_vertices, GlobalId cells_per_layer,
         std::vector<Real> layer_z);

    // ---- sizes
    GlobalId numPoints() const { return static_cast<GlobalId>(points_.size()); }
    GlobalId numCells() const { return static_cast<GlobalId>(cell_vertices_.size() / 8); }
    GlobalId numFaces() const { return static_cast<GlobalId>(owner_.size()); }
    GlobalId numInternalFaces() const { return static_cast<GlobalId>(neighbour_.size()); }
    GlobalId numBoundaryFaces() const { return numFaces() - numInternalFaces(); }

    // ---- points and cells
    const std::vector<Vec3>& points() const { return points_; }
    const std::vector<GlobalId>& cellVertices() const { return cell_vertices_; } // 8 per cell
    const std::vector<Vec3>& cellCentres() const { return cell_centres_; }
    const std::vector<Real>& cellVolumes() const { return volumes_; }
    const std::vector<Vec3>& cellLo() const { return cell_lo_; } // axis-aligned bounding boxes
    const std::vector<Vec3>& cellHi() const { return cell_hi_; }

    // ---- faces
    const std::vector<GlobalId>& owner() const { return owner_; }
    const std::vector<GlobalId>& neighbour() const { return neighbour_; } // internal faces only
    const std::vector<GlobalId>& faceVertices() const { return face_vertices_; } // 4 per face
    const std::vector<Vec3>& faceCentres() const { return face_centres_; }
    const std::vector<Vec3>& faceAreaVectors() const { return face_areas_; } // |S| = area
    // Owner-side weight w of linear interpolation, φ_f = w φ_owner + (1 − w) φ_neighbour, from
    // the distances of the cell centres to the face along its normal; 1 on boundary faces.
    const std::vector<Real>& faceWeights() const { return face_weights_; }
    bool isInternal(GlobalId face) const { return face < numInternalFaces(); }
    PatchRange patchRange(Patch patch) const { return patch_ranges_[static_cast<int>(patch)]; }
    Patch patchOf(GlobalId boundary_face) const;

    // ---- cell graph through internal faces (CSR, neighbours in increasing order; METIS-ready)
    const std::vector<std::int64_t>& adjacencyOffsets() const { return adjacency_offsets_; }
    const std::vector<std::int64_t>& adjacency() const { return adjacency_; }

    // ---- extrusion
    int numLayers() const { return static_cast<int>(layer_z_.size()) - 1; }
    GlobalId cellsPerLayer() const { return cells_per_layer_; }
    const std::vector<Real>& layerZ() const { return layer_z_; }
    int layerOf(GlobalId cell) const { return static_cast<int>(cell / cells_per_layer_); }
    // Largest distance of a wall vertex from the z axis: the radius of the tube the mesh wall
    // is inscribed in.
    Real wallRadius() const { return wall_radius_; }

    // ---- point location
    // The cell whose closed hexahedron contains p, or -1 if p is outside the mesh. A point on a
    // face, edge or vertex shared by several cells goes to the one with the smallest index (so,
    // on a layer boundary, to the layer below); decided exactly, never -1 inside.
    GlobalId locate(const Vec3& p) const;
    // As locate, and a point inside the closed cylinder of radius wallRadius() (relative
    // tolerance 1e-12) and z range but outside the inscribed polygon — a particle overhanging
    // the mesh wall — goes to the wall cell of its layer whose wall face is nearest in the
    // cross-section (ties: smallest index). -1 outside the cylinder.
    GlobalId locateNearest(const Vec3& p) const;
    // The two halves of locate, for callers that locate many points sharing coordinates:
    // locate(p) = layerContaining(z) · cellsPerLayer() + locateInSection(x, y) when both ≥ 0.
    int layerContaining(double z) const;                // -1 outside [z_0, z_L]
    GlobalId locateInSection(double x, double y) const; // -1 outside the polygon

    MeshQuality quality() const;

private:
    struct Point2 {
        double x = 0.0, y = 0.0;
    };
    struct WallEdge {
        GlobalId section_cell = 0;
        Point2 a, b;
    };

    void buildFaces();
    void computeGeometry();
    void buildAdjacency();
    void buildSection();
    bool sectionQuadContains(GlobalId section_cell, double x, double y) const;
    bool sectionQuadHoldsStrictly(GlobalId section_cell, double x, double y) const;
    void buildSectionRaster();
    GlobalId locateInBuckets(double x, double y) const;

    std::vector<Vec3> points_;
    std::vector<GlobalId> cell_vertices_;
    GlobalId cells_per_layer_ = 0;
    std::vector<Real> layer_z_;

    std::vector<Vec3> cell_centres_;
    std::vector<Real> volumes_;
    std::vector<Vec3> cell_lo_, cell_hi_;

    std::vector<GlobalId> owner_, neighbour_, face_vertices_;
    std::vector<Vec3> face_centres_, face_areas_;
    std::vector<Real> face_weights_;
    std::array<PatchRange, num_patches> patch_ranges_{};

    std::vector<std::int64_t> adjacency_offsets_, adjacency_;

    // Cross-section of layer 0: 4 corners per quad (counter-clockwise) and a bucket grid.
    std::vector<Point2> section_corners_;
    Point2 section_lo_, section_hi_;
    int grid_nx_ = 1, grid_ny_ = 1;
    double grid_dx_ = 1.0, grid_dy_ = 1.0;
    std::vector<std::int32_t> bucket_offsets_, bucket_cells_; // CSR, cells ascending
    // A finer raster over the same box: the quad that holds a pixel, slightly enlarged, strictly
    // inside, or -1 where a pixel touches an edge (those points take the buckets).
    int raster_n_ = 0;
    double raster_dx_ = 1.0, raster_dy_ = 1.0;
    std::vector<std::int32_t> raster_cells_;
    std::vector<WallEdge> wall_edges_;
    Real wall_radius_ = 0.0;
};

} // namespace tubebed::mesh
