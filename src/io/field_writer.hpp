#pragma once
// fields.h5: the mesh once (/mesh/points N_p×3, /mesh/cells N_c×8 in VTK hexahedron order) and
// one group /step_NNNNNNNN per snapshot (attribute `time`, s) with the cell fields eps (fluid
// volume fraction), U (N_c×3, m/s) and p (Pa), all in global cell order. Each rank hands over
// its owned cells as global ids with their values, in any order; the writer sorts them and
// writes each contiguous run of ids as one hyperslab (a slab is a single run, a METIS part a
// few hundred), collectively. Flushed per snapshot, with the sidecar fields.xdmf rewritten
// atomically after it (once large, at most 2 s behind: xdmf.hpp); the resolved case is the file
// attribute `case_yaml`. Layout: docs/output.md.

#include "core/types.hpp"
#include "mesh/mesh.hpp"
#include "parallel/communicator.hpp"

#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace tubebed::io {

// This rank's owned cells (global ids) and their values, all spans of the same length.
struct CellFields {
    std::span<const GlobalId> cells;
    std::span<const Real> eps;
    std::span<const Vec3> U;
    std::span<const Real> p;
};

class FieldWriter {
public:
    // Collective. The mesh geometry is the same on every rank (the mesh is replicated); rank 0
    // writes it. points: the vertices; cell_vertices: 8 point indices per cell (VTK order).
    FieldWriter(const parallel::Communicator& comm, std::string path, const std::string& case_yaml,
                std::span<const Vec3> points, std::span<const GlobalId> cell_vertices);
    FieldWriter(const parallel::Communicator& comm, std::string path, const std::string& case_yaml,
                const mesh::Mesh& mesh)
        : FieldWriter(comm, std::move(path), case_yaml, mesh.points(), mesh.cellVertices()) {}
    // A restarted run: opens the existing file and keeps its complete snapshots up to
    // resume_after_step, dropping later ones; creates it if it is missing.
    FieldWriter(const parallel::Communicator& comm, std::string path, const std::string& case_yaml,
                const mesh::Mesh& mesh, std::int64_t resume_after_step);
    ~FieldWriter();
    FieldWriter(const FieldWriter&) = delete;
    FieldWriter& operator=(const FieldWriter&) = delete;

    // Collective: one snapshot, group step_<step>; steps must increase from call to call.
    // Throws InternalError unless the ranks' cells together are every cell exactly once (a
    // rank's own ids are checked for range and repeats; the total over ranks is checked).
    void write(std::int64_t step, double time, const CellFields& fields);

    const std::string& path() const;
    std::string xdmfPath() const;
    // Not collective: brings the sidecar up to date now (it may lag by up to 2 s of wall time
    // once it is large; see xdmf.hpp). Also done by the destructor. Call before a checkpoint.
    void updateSidecar();
    std::int64_t numCells() const;

private:
    struct State;
    std::unique_ptr<State> state_;
};

} // namespace tubebed::io
