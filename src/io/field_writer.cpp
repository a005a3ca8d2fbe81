// Collective parallel-HDF5 writer of the cell fields (see field_writer.hpp).

#include "io/field_writer.hpp"

#include "core/error.hpp"
#include "io/hdf5_support.hpp"
#include "io/xdmf.hpp"

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tubebed::io {

struct FieldWriter::State {
    State(const parallel::Communicator& communicator, std::string file_path)
        : comm(communicator), path(std::move(file_path)) {}
    parallel::Communicator comm;
    std::string path;
    hdf5::Handle file;
    hdf5::Handle transfer;
    std::int64_t num_points = 0;
    std::int64_t num_cells = 0;
    std::vector<XdmfFieldStep> steps;
    std::optional<XdmfSidecar> sidecar; // on rank 0

    std::string h5Name() const { return std::filesystem::path(path).filename().string(); }
};

FieldWriter::FieldWriter(const parallel::Communicator& comm, std::string path,
                         const std::string& case_yaml, std::span<const Vec3> points,
                         std::span<const GlobalId> cell_vertices)
    : state_(std::make_unique<State>(comm, std::move(path))) {
    TUBEBED_ASSERT(cell_vertices.size() % 8 == 0);
    const hdf5::SilenceErrors quiet;
    State& s = *state_;
    s.num_points = static_cast<std::int64_t>(points.size());
    s.num_cells = static_cast<std::int64_t>(cell_vertices.size() / 8);
    s.file = hdf5::createParallelFile(comm, s.path);
    s.transfer = hdf5::collectiveTransfer(s.path);
    hdf5::writeStringAttribute(s.file.get(), "format", "tubebed-fields", s.path);
    hdf5::writeInt64Attribute(s.file.get(), "format_version", 1, s.path);
    hdf5::writeStringAttribute(s.file.get(), "case_yaml", case_yaml, s.path);

    hdf5::Handle mesh = hdf5::createGroup(s.file.get(), "mesh", s.path);
    const bool root = comm.isRoot();
    hdf5::Handle point_set = hdf5::createDataset(mesh.get(), "points", H5T_IEEE_F64LE,
                                                 static_cast<hsize_t>(s.num_points), 3, s.path);
    hdf5::writeRows(point_set.get(), H5T_NATIVE_DOUBLE, 0,
                    root ? static_cast<hsize_t>(s.num_points) : 0, 3, points.data(),
                    s.transfer.get(), s.path);
    hdf5::Handle cell_set = hdf5::createDataset(mesh.get(), "cells", H5T_STD_I64LE,
                                                static_cast<hsize_t>(s.num_cells), 8, s.path);
    hdf5::writeRows(cell_set.get(), H5T_NATIVE_INT64, 0,
                    root ? static_cast<hsize_t>(s.num_cells) : 0, 8, cell_vertices.data(),
                    s.transfer.get(), s.path);
    point_set.reset();
    cell_set.reset();
    mesh.reset();
    hdf5::flush(s.file.get(), s.path);
    if (root)
        s.sidecar.emplace(xdmfPath(), "fields");
}

FieldWriter::FieldWriter(const parallel::Communicator& comm, std::string path,
                         const std::string& case_yaml, const mesh::Mesh& mesh,
                         std::int64_t resume_after_step)
    : state_(std::make_unique<State>(comm, path)) {
    if (comm.max(std::filesystem::exists(path) ? 0 : 1) != 0) {
        state_ = FieldWriter(comm, std::move(path), case_yaml, mesh).state_;
        return;
    }
    const hdf5::SilenceErrors quiet;
    State& s = *state_;
    s.num_points = static_cast<std::int64_t>(mesh.points().size());
    s.num_cells = static_cast<std::int64_t>(mesh.numCells());
    s.file = hdf5::openParallelFile(comm, s.path);
    s.transfer = hdf5::collectiveTransfer(s.path);
    const auto kept = hdf5::pruneSnapshots(s.file.get(), resume_after_step, s.path);
    if (comm.isRoot())
        s.sidecar.emplace(xdmfPath(), "fields");
    for (const auto& [step, time] : kept) {
        s.steps.push_back({step, time});
        if (s.sidecar)
            s.sidecar->add(fieldGridXdmf(s.h5Name(), s.num_points, s.num_cells, s.steps.back()));
    }
    hdf5::flush(s.file.get(), s.path);
}

FieldWriter::~FieldWriter() = default;

const std::string& FieldWriter::path() const {
    return state_->path;
}

std::string FieldWriter::xdmfPath() const {
    return std::filesystem::path(state_->path).replace_extension(".xdmf").string();
}

void FieldWriter::updateSidecar() {
    if (state_->sidecar)
        state_->sidecar->update();
}

std::int64_t FieldWriter::numCells() const {
    return state_->num_cells;
}

void FieldWriter::write(std::int64_t step, double time, const CellFields& fields) {
    State& s = *state_;
    const std::size_t n = fields.cells.size();
    // Checked on every rank together, so that a bad rank cannot leave the others waiting in a
    // collective call.
    int bad = fields.eps.size() == n && fields.U.size() == n && fields.p.size() == n ? 0 : 1;
    TUBEBED_ASSERT(s.steps.empty() || step > s.steps.back().step);

    // HDF5 visits a selection in file order, so the values go in increasing global id.
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return fields.cells[a] < fields.cells[b]; });
    std::vector<std::pair<hsize_t, hsize_t>> runs;
    std::vector<Real> eps(n), p(n);
    std::vector<Vec3> velocity(n);
    for (std::size_t k = 0; k < n && bad == 0; ++k) {
        const GlobalId cell = fields.cells[order[k]];
        if (cell < 0 || cell >= s.num_cells || (k > 0 && cell == fields.cells[order[k - 1]])) {
            bad = 1;
            break;
        }
        const auto row = static_cast<hsize_t>(cell);
        if (!runs.empty() && runs.back().first + runs.back().second == row)
            ++runs.back().second;
        else
            runs.emplace_back(row, 1);
        eps[k] = fields.eps[order[k]];
        velocity[k] = fields.U[order[k]];
        p[k] = fields.p[order[k]];
    }
    if (s.comm.max(bad) != 0 || s.comm.sum(static_cast<std::int64_t>(n)) != s.num_cells)
        throw InternalError("FieldWriter::write: the ranks' cells are not every one of the " +
                            std::to_string(s.num_cells) +
                            " cells exactly once, or a rank's spans differ in length");

    const hdf5::SilenceErrors quiet;
    hdf5::Handle group = hdf5::createUnlinkedGroup(s.file.get(), s.path);
    const auto all = static_cast<hsize_t>(s.num_cells);
    auto writeField = [&](const char* name, hsize_t columns, const void* data) {
        hdf5::Handle dataset =
            hdf5::createDataset(group.get(), name, H5T_IEEE_F64LE, all, columns, s.path);
        hdf5::writeRowRuns(dataset.get(), H5T_NATIVE_DOUBLE, runs, columns, data, s.transfer.get(),
                           s.path);
    };
    writeField("eps", 0, eps.data());
    writeField("U", 3, velocity.data());
    writeField("p", 0, p.data());
    // Written last: a group with a `time` attribute is a complete snapshot.
    hdf5::writeInt64Attribute(group.get(), "step", step, s.path);
    hdf5::writeDoubleAttribute(group.get(), "time", time, s.path);
    hdf5::commitSnapshotGroup(s.file.get(), group.get(), hdf5::stepGroupName(step), s.path);
    group.reset();

    s.steps.push_back({step, time});
    if (s.comm.isRoot()) {
        s.sidecar->add(fieldGridXdmf(s.h5Name(), s.num_points, s.num_cells, s.steps.back()));
    }
}

} // namespace tubebed::io
