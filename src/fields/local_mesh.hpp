#pragma once
// The part of the replicated mesh one rank computes on, in local numbering: the rank's owned
// cells (local 0..numOwned()-1) and its depth-1 halo, as the HaloPlan numbers them; every
// internal face that touches an owned cell (in global face order, so that both ranks sharing
// a face evaluate it with the same owner/neighbour orientation and get bit-identical fluxes);
// the boundary faces of the owned cells per patch; the finite-volume factors of each face; a
// CSR structure over the owned rows for matrix assembly; and the rank-contiguous global row
// numbering of the linear systems (owned cells in local order, offset by an exclusive scan).
// Every rank knows the partition, so the row of any halo cell is computed locally.

#include "core/types.hpp"
#include "mesh/mesh.hpp"
#include "parallel/communicator.hpp"
#include "parallel/halo.hpp"
#include "parallel/partition.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace tubebed::fields {

// Face-adjacency graph of the mesh in the form the partitioners and halo plans take.
parallel::CsrGraph cellGraph(const mesh::Mesh& mesh);

struct BoundaryFaces {
    std::vector<LocalIndex> owner; // local (owned) cell
    std::vector<GlobalId> global;  // mesh face index
    std::vector<Vec3> area;        // outward area vector
    std::vector<Vec3> centre;
    std::vector<Real> delta; // |S|² / ((x_f − x_P)·S): the one-sided normal-gradient factor

    std::size_t size() const { return owner.size(); }
};

class LocalMesh {
public:
    // plan: a depth-1 (or deeper) halo plan of `partition` on `comm`. Collective (one scan).
    LocalMesh(const mesh::Mesh& mesh, const parallel::Partition& partition,
              const parallel::HaloPlan& plan, const parallel::Communicator& comm);

    const mesh::Mesh& mesh() const { return *mesh_; }
    const parallel::HaloPlan& halo() const { return *plan_; }
    const parallel::Communicator& comm() const { return comm_; }

    LocalIndex numOwned() const { return num_owned_; }
    LocalIndex numLocal() const { return num_local_; }
    std::size_t numFaces() const { return face_owner.size(); }

    // ---- cells (per local cell)
    std::vector<GlobalId> cell_global;
    std::vector<Real> volume;
    std::vector<Vec3> centre;

    // ---- internal faces touching an owned cell
    std::vector<LocalIndex> face_owner, face_neighbour; // local cells, mesh orientation
    std::vector<GlobalId> face_global;
    std::vector<Vec3> face_area, face_centre;
    std::vector<Real> face_weight; // owner weight of linear interpolation
    // |S|² / (d·S) with d = x_N − x_P (guarded against d·S → 0): the orthogonal part of the
    // face-normal gradient, and the non-orthogonal remainder k = S − d |S|²/(d·S).
    std::vector<Real> face_delta;
    std::vector<Vec3> face_correction;

    // ---- boundary faces of owned cells, indexed by mesh::Patch
    std::array<BoundaryFaces, mesh::num_patches> patch;
    const BoundaryFaces& boundary(mesh::Patch p) const { return patch[static_cast<int>(p)]; }

    // ---- CSR over owned rows (off-diagonal entries only, columns are local cells)
    std::vector<std::int32_t> row_start; // numOwned() + 1
    std::vector<LocalIndex> column;
    // Slot of each internal face in the owner's / neighbour's row; -1 where that cell is halo.
    std::vector<std::int32_t> owner_slot, neighbour_slot;

    // ---- global rows of the linear systems
    std::int64_t first_row = 0;       // this rank's first row
    std::int64_t num_global_rows = 0; // = mesh cells
    std::vector<std::int64_t> row_of; // per local cell

private:
    const mesh::Mesh* mesh_;
    const parallel::HaloPlan* plan_;
    parallel::Communicator comm_;
    LocalIndex num_owned_ = 0;
    LocalIndex num_local_ = 0;
};

} // namespace tubebed::fields
