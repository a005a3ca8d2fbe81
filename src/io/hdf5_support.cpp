// HDF5 helpers of the output writers: parallel file creation, collective row writes by
// hyperslab, attributes, flushing.

#include "io/hdf5_support.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>

namespace tubebed::io::hdf5 {

SilenceErrors::SilenceErrors() {
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

SilenceErrors::~SilenceErrors() {
    H5Eset_auto2(H5E_DEFAULT, function_, data_);
}

void fail(const std::string& path, const std::string& reason) {
    throw Fault("output file '" + path + "': " + reason);
}

namespace {
// MPI-IO access with the metadata of a flush written by one collective call instead of many
// small writes spread over the ranks: a run killed during a flush (or with its ranks killed a
// moment apart) is far less likely to leave half-updated metadata.
Handle parallelAccess(const parallel::Communicator& comm, const std::string& path) {
    Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (!access.valid() || H5Pset_fapl_mpio(access.get(), comm.raw(), MPI_INFO_NULL) < 0 ||
        H5Pset_coll_metadata_write(access.get(), true) < 0)
        fail(path, "cannot set up MPI-IO file access");
    return access;
}
} // namespace

Handle createParallelFile(const parallel::Communicator& comm, const std::string& path) {
    Handle access = parallelAccess(comm, path);
    // The 1.8 format: readable by every HDF5 in use (ParaView's included) and allows attributes
    // larger than 64 kB (the resolved case text).
    if (H5Pset_libver_bounds(access.get(), H5F_LIBVER_V18, H5F_LIBVER_V18) < 0)
        fail(path, "cannot select the file format version");
    // The root group's links in dense storage from the start: converting from the compact form
    // at the ninth link rewrites several structures at once, the most fragile flush of a run.
    Handle creation(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    if (!creation.valid() || H5Pset_link_phase_change(creation.get(), 0, 0) < 0)
        fail(path, "cannot set up the root group's link storage");
    Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, creation.get(), access.get()), H5Fclose);
    if (!file.valid())
        throw InputError("cannot create output file '" + path +
                         "' (does the run folder exist and is it writable?)");
    return file;
}

Handle openParallelFile(const parallel::Communicator& comm, const std::string& path) {
    Handle access = parallelAccess(comm, path);
    Handle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, access.get()), H5Fclose);
    if (!file.valid())
        throw InputError("cannot open the output file '" + path + "' to continue it");
    return file;
}

namespace {
herr_t collectLink(hid_t, const char* name, const H5L_info_t*, void* names) {
    static_cast<std::vector<std::string>*>(names)->emplace_back(name);
    return 0;
}
} // namespace

std::vector<std::pair<std::int64_t, double>> pruneSnapshots(hid_t file, std::int64_t keep_through,
                                                            const std::string& path) {
    std::vector<std::string> names;
    if (H5Literate(file, H5_INDEX_NAME, H5_ITER_INC, nullptr, collectLink, &names) < 0)
        fail(path, "cannot list the snapshots");
    std::vector<std::pair<std::int64_t, double>> kept;
    for (const std::string& name : names) {
        if (name.rfind("step_", 0) != 0)
            continue;
        const std::int64_t step = std::stoll(name.substr(5));
        bool complete = false;
        double time = 0;
        {
            Handle group(H5Gopen2(file, name.c_str(), H5P_DEFAULT), H5Gclose);
            if (group.valid() && H5Aexists(group.get(), "time") > 0) {
                Handle attribute(H5Aopen(group.get(), "time", H5P_DEFAULT), H5Aclose);
                complete = H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &time) >= 0;
            }
        }
        if (complete && step <= keep_through)
            kept.emplace_back(step, time);
        else if (H5Ldelete(file, name.c_str(), H5P_DEFAULT) < 0)
            fail(path, "cannot remove snapshot " + name);
    }
    std::sort(kept.begin(), kept.end());
    return kept;
}

Handle collectiveTransfer(const std::string& path) {
    Handle transfer(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
    if (!transfer.valid() || H5Pset_dxpl_mpio(transfer.get(), H5FD_MPIO_COLLECTIVE) < 0)
        fail(path, "cannot set up collective transfers");
    return transfer;
}

Handle createGroup(hid_t location, const std::string& name, const std::string& path) {
    Handle group(H5Gcreate2(location, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                 H5Gclose);
    if (!group.valid())
        fail(path, "cannot create group " + name);
    return group;
}

Handle createUnlinkedGroup(hid_t file, const std::string& path) {
    Handle group(H5Gcreate_anon(file, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!group.valid())
        fail(path, "cannot create a snapshot group");
    return group;
}

Handle createDataset(hid_t location, const std::string& name, hid_t file_type, hsize_t rows,
                     hsize_t columns, const std::string& path) {
    const std::array<hsize_t, 2> dims = {rows, columns};
    Handle space(H5Screate_simple(columns > 0 ? 2 : 1, dims.data(), nullptr), H5Sclose);
    Handle dataset(H5Dcreate2(location, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                              H5P_DEFAULT, H5P_DEFAULT),
                   H5Dclose);
    if (!space.valid() || !dataset.valid())
        fail(path, "cannot create dataset " + name);
    return dataset;
}

void writeRows(hid_t dataset, hid_t memory_type, hsize_t first_row, hsize_t row_count,
               hsize_t columns, const void* data, hid_t transfer, const std::string& path) {
    std::vector<std::pair<hsize_t, hsize_t>> runs;
    if (row_count > 0)
        runs.emplace_back(first_row, row_count);
    writeRowRuns(dataset, memory_type, runs, columns, data, transfer, path);
}

void writeRowRuns(hid_t dataset, hid_t memory_type,
                  const std::vector<std::pair<hsize_t, hsize_t>>& runs, hsize_t columns,
                  const void* data, hid_t transfer, const std::string& path) {
    const int rank = columns > 0 ? 2 : 1;
    Handle file_space(H5Dget_space(dataset), H5Sclose);
    hsize_t total_rows = 0;
    if (H5Sselect_none(file_space.get()) < 0)
        fail(path, "cannot select rows");
    for (const auto& [first, count] : runs) {
        const std::array<hsize_t, 2> start = {first, 0};
        const std::array<hsize_t, 2> extent = {count, columns};
        if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_OR, start.data(), nullptr,
                                extent.data(), nullptr) < 0)
            fail(path, "cannot select rows");
        total_rows += count;
    }
    const std::array<hsize_t, 2> memory_dims = {total_rows, columns};
    Handle memory_space(H5Screate_simple(rank, memory_dims.data(), nullptr), H5Sclose);
    if (total_rows == 0)
        H5Sselect_none(memory_space.get());
    // A rank without rows still passes a valid pointer: some MPI-IO layers dereference it.
    const double placeholder = 0.0;
    if (H5Dwrite(dataset, memory_type, memory_space.get(), file_space.get(), transfer,
                 total_rows > 0 ? data : &placeholder) < 0)
        fail(path, "cannot write rows");
}

namespace {

template <typename T>
void writeScalarAttribute(hid_t location, const std::string& name, hid_t file_type,
                          hid_t memory_type, T value, const std::string& path) {
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attribute(
        H5Acreate2(location, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose);
    if (!attribute.valid() || H5Awrite(attribute.get(), memory_type, &value) < 0)
        fail(path, "cannot write attribute " + name);
}

} // namespace

void writeStringAttribute(hid_t location, const std::string& name, const std::string& value,
                          const std::string& path) {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), value.size() + 1);
    H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attribute(
        H5Acreate2(location, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose);
    if (!attribute.valid() || H5Awrite(attribute.get(), type.get(), value.c_str()) < 0)
        fail(path, "cannot write attribute " + name);
}

void writeDoubleAttribute(hid_t location, const std::string& name, double value,
                          const std::string& path) {
    writeScalarAttribute(location, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, value, path);
}

void writeInt64Attribute(hid_t location, const std::string& name, std::int64_t value,
                         const std::string& path) {
    writeScalarAttribute(location, name, H5T_STD_I64LE, H5T_NATIVE_INT64, value, path);
}

namespace {
// HDF5 writes the superblock, whose end-of-file address covers all the space allocated so far,
// before it sets the file's length to that address: a run killed in between leaves a file too
// short to open ("truncated file"). What is allocated but not yet on disk when a flush starts is
// metadata (dataset space is allocated when a dataset is created, and the datasets are written
// by then), far less than this margin; the file is lengthened by it before a flush and trimmed
// to the superblock's end-of-file address after it. (H5Fget_eoa does not serve MPI-IO files.)
constexpr MPI_Offset unwritten_metadata_bound = 1 << 20;

// The end-of-file address of a version 2 or 3 superblock at offset 0 with 8-byte addresses (the
// formats these writers create), or -1.
MPI_Offset superblockEnd(MPI_File file) {
    std::array<unsigned char, 36> head{};
    MPI_Status status;
    if (MPI_File_read_at(file, 0, head.data(), static_cast<int>(head.size()), MPI_BYTE, &status) !=
        MPI_SUCCESS)
        return -1;
    constexpr std::array<unsigned char, 8> signature = {0x89, 'H',  'D',  'F',
                                                        '\r', '\n', 0x1a, '\n'};
    if (!std::equal(signature.begin(), signature.end(), head.begin()) ||
        (head[8] != 2 && head[8] != 3) || head[9] != 8)
        return -1;
    auto address = [&](std::size_t at) {
        std::uint64_t value = 0;
        for (std::size_t k = 0; k < 8; ++k)
            value |= static_cast<std::uint64_t>(head[at + k]) << (8 * k);
        return value;
    };
    if (address(12) != 0) // base address
        return -1;
    return static_cast<MPI_Offset>(address(28));
}

struct ParallelFile {
    MPI_File file = MPI_FILE_NULL;
    MPI_Comm comm = MPI_COMM_NULL;
    ParallelFile() = default;
    ParallelFile(const ParallelFile&) = delete;
    ParallelFile& operator=(const ParallelFile&) = delete;
    ~ParallelFile() {
        if (comm != MPI_COMM_NULL)
            MPI_Comm_free(&comm);
    }
};

// The MPI-IO handle and communicator of a parallel file; file stays null for other drivers.
void reach(hid_t file, ParallelFile& out, const std::string& path) {
    Handle access(H5Fget_access_plist(file), H5Pclose);
    if (!access.valid() || H5Pget_driver(access.get()) != H5FD_MPIO)
        return;
    MPI_Info info = MPI_INFO_NULL;
    void* handle = nullptr;
    if (H5Pget_fapl_mpio(access.get(), &out.comm, &info) < 0 ||
        H5Fget_vfd_handle(file, H5P_DEFAULT, &handle) < 0)
        fail(path, "cannot reach the MPI-IO file");
    if (info != MPI_INFO_NULL)
        MPI_Info_free(&info);
    out.file = *static_cast<MPI_File*>(handle);
}
// H5Fflush between a lengthening of the file and a trim to the superblock's end (see above).
void flushReached(hid_t file, const ParallelFile& parallel, const std::string& path) {
    if (parallel.file != MPI_FILE_NULL) {
        MPI_Offset length = 0, longest = 0;
        if (MPI_File_get_size(parallel.file, &length) != MPI_SUCCESS ||
            MPI_Allreduce(&length, &longest, 1, MPI_OFFSET, MPI_MAX, parallel.comm) !=
                MPI_SUCCESS ||
            MPI_File_set_size(parallel.file, longest + unwritten_metadata_bound) != MPI_SUCCESS)
            fail(path, "cannot lengthen the file before a flush");
    }
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0)
        fail(path, "cannot flush");
    if (parallel.file != MPI_FILE_NULL) {
        // Every rank reads the same superblock, so all take the same branch.
        const MPI_Offset end = superblockEnd(parallel.file);
        if (end > 0 && MPI_File_set_size(parallel.file, end) != MPI_SUCCESS)
            fail(path, "cannot trim the file after a flush");
    }
}
} // namespace

void flush(hid_t file, const std::string& path) {
    ParallelFile parallel;
    reach(file, parallel, path);
    flushReached(file, parallel, path);
}

void commitSnapshotGroup(hid_t file, hid_t group, const std::string& name,
                         const std::string& path) {
    commitSnapshotGroups(file, std::span<const hid_t>(&group, 1),
                         std::span<const std::string>(&name, 1), path);
}

void commitSnapshotGroups(hid_t file, std::span<const hid_t> groups,
                          std::span<const std::string> names, const std::string& path) {
    if (groups.size() != names.size())
        throw InternalError("commitSnapshotGroups: " + std::to_string(groups.size()) +
                            " groups for " + std::to_string(names.size()) + " names");
    ParallelFile parallel; // reached once for both flushes
    reach(file, parallel, path);
    flushReached(file, parallel, path);
    for (std::size_t k = 0; k < groups.size(); ++k)
        if (H5Olink(groups[k], file, names[k].c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
            fail(path, "cannot link snapshot group " + names[k]);
    flushReached(file, parallel, path);
}

std::string stepGroupName(std::int64_t step) {
    char name[32];
    std::snprintf(name, sizeof(name), "step_%08lld", static_cast<long long>(step));
    return name;
}

} // namespace tubebed::io::hdf5
