#pragma once
// Small RAII and collective-write helpers over the HDF5 C API, shared by the output writers of
// this module. Internal to src/io: public io headers never include this (nor hdf5.h), so the
// rest of the code does not see HDF5. Every function that touches a file opened with the MPI-IO
// driver is collective unless it says otherwise.

#include "core/types.hpp"
#include "parallel/communicator.hpp"

#include <array>
#include <cstdint>
#include <hdf5.h>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace tubebed::io::hdf5 {

// Owns an HDF5 identifier and closes it with the matching function.
class Handle {
public:
    Handle() = default;
    Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    Handle(Handle&& other) noexcept
        : id_(std::exchange(other.id_, H5I_INVALID_HID)), close_(other.close_) {}
    Handle& operator=(Handle&& other) noexcept {
        if (this != &other) {
            reset();
            id_ = std::exchange(other.id_, H5I_INVALID_HID);
            close_ = other.close_;
        }
        return *this;
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { reset(); }

    hid_t get() const { return id_; }
    bool valid() const { return id_ >= 0; }
    void reset() {
        if (id_ >= 0 && close_ != nullptr)
            close_(id_);
        id_ = H5I_INVALID_HID;
    }

private:
    hid_t id_ = H5I_INVALID_HID;
    herr_t (*close_)(hid_t) = nullptr;
};

// HDF5 prints its error stack by default; our errors say what failed in one line instead.
class SilenceErrors {
public:
    SilenceErrors();
    SilenceErrors(const SilenceErrors&) = delete;
    SilenceErrors& operator=(const SilenceErrors&) = delete;
    ~SilenceErrors();

private:
    H5E_auto2_t function_ = nullptr;
    void* data_ = nullptr;
};

// Throws Fault "<what>: <path>: <reason>" (output that cannot be written ends the run).
[[noreturn]] void fail(const std::string& path, const std::string& reason);

// Creates (truncating) a file for collective parallel access on `comm`.
Handle createParallelFile(const parallel::Communicator& comm, const std::string& path);

// Opens an existing file for collective parallel read-write access (InputError if it cannot).
Handle openParallelFile(const parallel::Communicator& comm, const std::string& path);

// A restarted run's snapshot file: keeps the root's snapshot groups (step_NNNNNNNN) with a step
// ≤ keep_through and a `time` attribute (complete), deletes every other one (written after the
// checkpoint, or in flight when the run was killed). Collective: every rank deletes the same
// links. Returns the kept (step, time) in increasing step order.
std::vector<std::pair<std::int64_t, double>> pruneSnapshots(hid_t file, std::int64_t keep_through,
                                                            const std::string& path);

// A dataset transfer property list asking for collective MPI-IO.
Handle collectiveTransfer(const std::string& path);

Handle createGroup(hid_t location, const std::string& name, const std::string& path);

// A snapshot is built in a group that no link reaches yet, flushed, and only then linked into
// the file (commitSnapshotGroup): a run killed while writing it can then only catch the short
// update of the root group's links, not the long write of the snapshot's datasets. Collective.
Handle createUnlinkedGroup(hid_t file, const std::string& path);
void commitSnapshotGroup(hid_t file, hid_t group, const std::string& name, const std::string& path);
// Several at once, with the same two flushes: before the links and after them.
void commitSnapshotGroups(hid_t file, std::span<const hid_t> groups,
                          std::span<const std::string> names, const std::string& path);

// A dataset of shape (rows) if columns == 0, else (rows, columns).
Handle createDataset(hid_t location, const std::string& name, hid_t file_type, hsize_t rows,
                     hsize_t columns, const std::string& path);

// Every rank writes the rows [first_row, first_row + row_count) from `data` (row-major,
// max(columns, 1) values per row); ranks without rows still take part.
void writeRows(hid_t dataset, hid_t memory_type, hsize_t first_row, hsize_t row_count,
               hsize_t columns, const void* data, hid_t transfer, const std::string& path);

// Every rank writes the rows runs[k].first .. +runs[k].second in that order, taking them one
// after the other from `data` (which must list them in increasing row order, as HDF5 visits a
// selection in file order).
void writeRowRuns(hid_t dataset, hid_t memory_type,
                  const std::vector<std::pair<hsize_t, hsize_t>>& runs, hsize_t columns,
                  const void* data, hid_t transfer, const std::string& path);

void writeStringAttribute(hid_t location, const std::string& name, const std::string& value,
                          const std::string& path);
void writeDoubleAttribute(hid_t location, const std::string& name, double value,
                          const std::string& path);
void writeInt64Attribute(hid_t location, const std::string& name, std::int64_t value,
                         const std::string& path);

// Pushes everything written so far to the file, so that a run killed later leaves a file that
// reads back up to here.
void flush(hid_t file, const std::string& path);

// "step_00000042": the group name of snapshot 42.
std::string stepGroupName(std::int64_t step);

static_assert(sizeof(Vec3) == 3 * sizeof(Real), "Vec3 arrays are written as N×3 doubles");

} // namespace tubebed::io::hdf5
