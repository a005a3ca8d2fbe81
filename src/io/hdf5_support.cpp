// HDF5 helpers of the output writers: parallel file creation, collective row writes by
// hyperslab, attributes, flushing.

#include "io/hdf5_support.hpp"

#include "core/error.hpp"

#include <algorithm>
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

Handle createParallelFile(const parallel::Communicator& comm, const std::string& path) {
    Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (!access.valid() || H5Pset_fapl_mpio(access.get(), comm.raw(), MPI_INFO_NULL) < 0)
        fail(path, "cannot set up MPI-IO file access");
    // The 1.8 format: readable by every HDF5 in use (ParaView's included) and allows attributes
    // larger than 64 kB (the resolved case text).
    if (H5Pset_libver_bounds(access.get(), H5F_LIBVER_V18, H5F_LIBVER_V18) < 0)
        fail(path, "cannot select the file format version");
    Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()), H5Fclose);
    if (!file.valid())
        throw InputError("cannot create output file '" + path +
                         "' (does the run folder exist and is it writable?)");
    return file;
}

Handle openParallelFile(const parallel::Communicator& comm, const std::string& path) {
    Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (!access.valid() || H5Pset_fapl_mpio(access.get(), comm.raw(), MPI_INFO_NULL) < 0)
        fail(path, "cannot set up MPI-IO file access");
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

void flush(hid_t file, const std::string& path) {
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0)
        fail(path, "cannot flush");
}

std::string stepGroupName(std::int64_t step) {
    char name[32];
    std::snprintf(name, sizeof(name), "step_%08lld", static_cast<long long>(step));
    return name;
}

} // namespace tubebed::io::hdf5
