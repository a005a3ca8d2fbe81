#pragma once
// The rank's view of the mesh for the coupling: its local cells as the halo plan numbers them
// (owned first, then halo cells), their volumes, and for every owned cell the internal faces to
// its neighbours with the orthogonal diffusion coefficient a_f = |S|² / (d·S) (m), d the vector
// between the cell centres. The faces of a cell are kept in increasing global order of the
// neighbour, so a row sum is evaluated in the same order whatever the partition, and results on
// one and on several ranks agree to round-off. The mesh is replicated, so global figures
// (extreme row ratios for the smoother's eigenvalue bounds) are computed here identically on every
// rank without communication.

#include "core/types.hpp"
#include "mesh/mesh.hpp"
#include "parallel/halo.hpp"

#include <cstdint>
#include <vector>

namespace tubebed::coupling {

class CouplingCells {
public:
    // plan: a halo plan of depth ≥ 1 over the mesh's face graph. Both must outlive this object.
    CouplingCells(const mesh::Mesh& mesh, const parallel::HaloPlan& plan);

    const mesh::Mesh& mesh() const { return *mesh_; }
    const parallel::HaloPlan& halo() const { return *plan_; }

    LocalIndex numOwned() const { return plan_->numOwned(); }
    LocalIndex numLocal() const { return plan_->numLocal(); }
    LocalIndex localOf(GlobalId global) const { return plan_->localOf(global); } // -1: absent
    GlobalId globalOf(LocalIndex local) const { return plan_->globalOf(local); }
    Real volume(LocalIndex local) const { return volume_[static_cast<std::size_t>(local)]; }
    const std::vector<Real>& volumes() const { return volume_; } // per local cell, m³

    // Faces of owned cell c: entries [face_start[c], face_start[c+1]) of face_neighbour (local
    // index) and face_coefficient (a_f, m).
    std::vector<std::int32_t> face_start;
    std::vector<LocalIndex> face_neighbour;
    std::vector<Real> face_coefficient;

    // Σ_f a_f of every global cell (m): the diagonal of the diffusion operator.
    const std::vector<Real>& globalDiagonal() const { return global_diagonal_; }

    // Smallest cell thickness over the mesh, V / (largest face area) (m): a lower bound on the
    // distance between opposite faces, used to turn a support radius into a halo depth.
    Real minThickness() const { return min_thickness_; }

private:
    const mesh::Mesh* mesh_;
    const parallel::HaloPlan* plan_;
    std::vector<Real> volume_;
    std::vector<Real> global_diagonal_;
    Real min_thickness_ = 0;
};

// Halo depth (graph distance) that covers every cell within `support_radius` of a point of an
// owned cell: ⌈radius / thickness⌉ + 1, conservative for the O-grid and box meshes.
// |S|²/(d·S) of an internal face, d from the owner's to the neighbour's centre (InputError if
// d·S ≤ 0): the orthogonal finite-volume diffusion coefficient.
Real faceCoefficient(const mesh::Mesh& mesh, GlobalId face);

int haloDepthFor(const mesh::Mesh& mesh, Real support_radius);

} // namespace tubebed::coupling
