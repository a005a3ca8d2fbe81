// Local mesh construction: face selection, geometric factors, CSR slots, global rows.
#include "fields/local_mesh.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace tubebed::fields {

namespace {
inline std::size_t idx(std::int64_t i) {
    return static_cast<std::size_t>(i);
}
} // namespace

parallel::CsrGraph cellGraph(const mesh::Mesh& mesh) {
    parallel::CsrGraph graph;
    graph.offsets = mesh.adjacencyOffsets();
    graph.adjacency = mesh.adjacency();
    return graph;
}

LocalMesh::LocalMesh(const mesh::Mesh& mesh, const parallel::Partition& partition,
                     const parallel::HaloPlan& plan, const parallel::Communicator& comm)
    : mesh_(&mesh), plan_(&plan), comm_(comm) {
    if (partition.numCells() != mesh.numCells())
        throw InternalError("local mesh: the partition does not match the mesh");
    if (plan.depth() < 1)
        throw InternalError("local mesh: the halo plan needs depth ≥ 1");
    num_owned_ = plan.numOwned();
    num_local_ = plan.numLocal();
    const auto local_count = idx(num_local_);

    cell_global.assign(plan.localToGlobal().begin(), plan.localToGlobal().end());
    volume.resize(local_count);
    centre.resize(local_count);
    for (std::size_t c = 0; c < local_count; ++c) {
        volume[c] = mesh.cellVolumes()[idx(cell_global[c])];
        centre[c] = mesh.cellCentres()[idx(cell_global[c])];
    }

    // Internal faces with at least one owned side. A face between a halo cell and a cell
    // beyond the halo cannot touch an owned cell, so both sides of a selected face are local.
    const auto& owners = mesh.owner();
    const auto& neighbours = mesh.neighbour();
    for (GlobalId f = 0; f < mesh.numInternalFaces(); ++f) {
        const LocalIndex o = plan.localOf(owners[idx(f)]);
        const LocalIndex n = plan.localOf(neighbours[idx(f)]);
        const bool owner_owned = o >= 0 && o < num_owned_;
        const bool neighbour_owned = n >= 0 && n < num_owned_;
        if (!owner_owned && !neighbour_owned)
            continue;
        if (o < 0 || n < 0)
            throw InternalError("local mesh: face " + std::to_string(f) +
                                " of an owned cell reaches outside the halo");
        face_owner.push_back(o);
        face_neighbour.push_back(n);
        face_global.push_back(f);
        const Vec3& area = mesh.faceAreaVectors()[idx(f)];
        face_area.push_back(area);
        face_centre.push_back(mesh.faceCentres()[idx(f)]);
        face_weight.push_back(mesh.faceWeights()[idx(f)]);
        const Vec3 d = centre[idx(n)] - centre[idx(o)];
        const Real area2 = area.squaredNorm();
        // Guard as OpenFOAM does: d·S never below 5 % of |d||S|.
        const Real ds = std::max(d.dot(area), 0.05 * d.norm() * std::sqrt(area2));
        face_delta.push_back(area2 / ds);
        face_correction.push_back(area - d * (area2 / ds));
    }

    for (int p = 0; p < mesh::num_patches; ++p) {
        const mesh::PatchRange range = mesh.patchRange(static_cast<mesh::Patch>(p));
        BoundaryFaces& faces = patch[static_cast<std::size_t>(p)];
        for (GlobalId f = range.start; f < range.start + range.count; ++f) {
            const LocalIndex o = plan.localOf(owners[idx(f)]);
            if (o < 0 || o >= num_owned_)
                continue;
            const Vec3& area = mesh.faceAreaVectors()[idx(f)];
            const Vec3& fc = mesh.faceCentres()[idx(f)];
            const Real area2 = area.squaredNorm();
            const Vec3 d = fc - centre[idx(o)];
            const Real ds = std::max(d.dot(area), 0.05 * d.norm() * std::sqrt(area2));
            faces.owner.push_back(o);
            faces.global.push_back(f);
            faces.area.push_back(area);
            faces.centre.push_back(fc);
            faces.delta.push_back(area2 / ds);
        }
    }

    // Global rows: each rank's cells ascending (the HaloPlan order), ranks in order.
    const std::vector<std::int64_t> counts = [&] {
        std::vector<std::int64_t> c(idx(partition.num_parts), 0);
        for (int owner : partition.owner)
            ++c[idx(owner)];
        return c;
    }();
    std::vector<std::int64_t> rank_offset(idx(partition.num_parts) + 1, 0);
    std::partial_sum(counts.begin(), counts.end(), rank_offset.begin() + 1);
    first_row = rank_offset[idx(comm.rank())];
    num_global_rows = rank_offset.back();
    if (comm.exclusiveScan(num_owned_) != first_row)
        throw InternalError("local mesh: row offsets disagree with the partition");
    std::vector<std::int64_t> global_row(idx(mesh.numCells()));
    std::vector<std::int64_t> next(rank_offset.begin(), rank_offset.end() - 1);
    for (GlobalId c = 0; c < mesh.numCells(); ++c)
        global_row[idx(c)] = next[idx(partition.owner[idx(c)])]++;
    row_of.resize(local_count);
    for (std::size_t c = 0; c < local_count; ++c)
        row_of[c] = global_row[idx(cell_global[c])];

    // CSR over owned rows, columns sorted by global row (the order PETSc stores them in).
    std::vector<std::vector<std::pair<std::int64_t, std::size_t>>> rows(idx(num_owned_));
    for (std::size_t f = 0; f < face_owner.size(); ++f) {
        if (face_owner[f] < num_owned_)
            rows[idx(face_owner[f])].push_back({row_of[idx(face_neighbour[f])], 2 * f});
        if (face_neighbour[f] < num_owned_)
            rows[idx(face_neighbour[f])].push_back({row_of[idx(face_owner[f])], 2 * f + 1});
    }
    owner_slot.assign(face_owner.size(), -1);
    neighbour_slot.assign(face_owner.size(), -1);
    row_start.assign(idx(num_owned_) + 1, 0);
    for (std::size_t r = 0; r < rows.size(); ++r) {
        std::sort(rows[r].begin(), rows[r].end());
        row_start[r + 1] = row_start[r] + static_cast<std::int32_t>(rows[r].size());
        for (const auto& [global, code] : rows[r]) {
            const auto slot = static_cast<std::int32_t>(column.size());
            const std::size_t f = code / 2;
            if (code % 2 == 0) {
                owner_slot[f] = slot;
                column.push_back(face_neighbour[f]);
            } else {
                neighbour_slot[f] = slot;
                column.push_back(face_owner[f]);
            }
        }
    }
}

} // namespace tubebed::fields
