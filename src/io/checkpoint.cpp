// checkpoint.h5 (see checkpoint.hpp).

#include "io/checkpoint.hpp"

#include "core/error.hpp"
#include "io/hdf5_support.hpp"

#include <cstdio>
#include <filesystem>

namespace tubebed::io {

namespace {

constexpr const char* format_name = "tubebed-checkpoint";

void writeArray(hid_t file, const std::string& name, hid_t file_type, hid_t memory_type,
                std::size_t count, const void* data, const std::string& path) {
    const hsize_t dims[1] = {static_cast<hsize_t>(count)};
    hdf5::Handle space(H5Screate_simple(1, dims, nullptr), H5Sclose);
    hdf5::Handle set(H5Dcreate2(file, name.c_str(), file_type, space.get(), H5P_DEFAULT,
                                H5P_DEFAULT, H5P_DEFAULT),
                     H5Dclose);
    if (!set.valid() ||
        (count > 0 && H5Dwrite(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0))
        hdf5::fail(path, "cannot write the checkpoint array '" + name + "'");
}

template <typename T>
std::vector<T> readArray(hid_t file, const std::string& name, hid_t memory_type,
                         const std::string& path) {
    hdf5::Handle set(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.valid())
        throw InputError(path + ": checkpoint array '" + name + "' cannot be read");
    hdf5::Handle space(H5Dget_space(set.get()), H5Sclose);
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    std::vector<T> values(static_cast<std::size_t>(count));
    if (count > 0 &&
        H5Dread(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
        throw InputError(path + ": checkpoint array '" + name + "' cannot be read");
    return values;
}

herr_t collectName(hid_t, const char* name, const H5L_info_t*, void* names) {
    static_cast<std::vector<std::string>*>(names)->emplace_back(name);
    return 0;
}

herr_t collectAttribute(hid_t, const char* name, const H5A_info_t*, void* names) {
    static_cast<std::vector<std::string>*>(names)->emplace_back(name);
    return 0;
}

} // namespace

const std::vector<double>& CheckpointData::real(const std::string& name,
                                                const std::string& path) const {
    const auto found = reals.find(name);
    if (found == reals.end())
        throw InputError(path + ": the checkpoint has no '" + name + "'");
    return found->second;
}

const std::vector<std::int64_t>& CheckpointData::integer(const std::string& name,
                                                         const std::string& path) const {
    const auto found = integers.find(name);
    if (found == integers.end())
        throw InputError(path + ": the checkpoint has no '" + name + "'");
    return found->second;
}

double CheckpointData::attribute(const std::string& name, const std::string& path) const {
    const auto found = attributes.find(name);
    if (found == attributes.end())
        throw InputError(path + ": the checkpoint has no attribute '" + name + "'");
    return found->second;
}

void writeCheckpoint(const parallel::Communicator& comm, const std::string& path,
                     const CheckpointData& data) {
    std::string failure;
    if (comm.isRoot()) {
        const std::string temporary = path + ".tmp";
        try {
            const hdf5::SilenceErrors quiet;
            {
                hdf5::Handle file(
                    H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                    H5Fclose);
                if (!file.valid())
                    hdf5::fail(temporary, "cannot create the checkpoint");
                hdf5::writeStringAttribute(file.get(), "format", format_name, temporary);
                hdf5::writeInt64Attribute(file.get(), "format_version", 1, temporary);
                hdf5::writeStringAttribute(file.get(), "case_yaml", data.case_yaml, temporary);
                for (const auto& [name, value] : data.attributes)
                    hdf5::writeDoubleAttribute(file.get(), name, value, temporary);
                for (const auto& [name, values] : data.reals)
                    writeArray(file.get(), "real_" + name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                               values.size(), values.data(), temporary);
                for (const auto& [name, values] : data.integers)
                    writeArray(file.get(), "int_" + name, H5T_STD_I64LE, H5T_NATIVE_INT64,
                               values.size(), values.data(), temporary);
                hdf5::flush(file.get(), temporary);
            }
            std::error_code error;
            std::filesystem::rename(temporary, path, error);
            if (error)
                failure = path + ": cannot move the new checkpoint into place: " + error.message();
        } catch (const std::exception& error) {
            failure = error.what();
        }
    }
    if (comm.max(failure.empty() ? 0 : 1) != 0)
        throw Fault(failure.empty() ? "checkpoint: rank 0 could not write " + path : failure);
}

CheckpointData readCheckpoint(const std::string& path) {
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error)) {
        if (std::filesystem::path(path).filename() == "settled.h5")
            throw InputError(path + ": no settled bed there (a coupled run writes settled.h5 when "
                                    "its settling stage ends; --from needs such a run)");
        throw InputError(path +
                         ": no checkpoint there (runs write checkpoint.h5 every "
                         "output.checkpoint_interval and when stopped by SIGTERM or SIGUSR1)");
    }
    const hdf5::SilenceErrors quiet;
    hdf5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.valid())
        throw InputError(path + ": not a readable HDF5 checkpoint");
    CheckpointData data;
    std::vector<std::string> names;
    H5Literate(file.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collectName, &names);
    for (const std::string& name : names) {
        if (name.rfind("real_", 0) == 0)
            data.reals[name.substr(5)] =
                readArray<double>(file.get(), name, H5T_NATIVE_DOUBLE, path);
        else if (name.rfind("int_", 0) == 0)
            data.integers[name.substr(4)] =
                readArray<std::int64_t>(file.get(), name, H5T_NATIVE_INT64, path);
    }
    std::vector<std::string> attribute_names;
    H5Aiterate(file.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collectAttribute, &attribute_names);
    bool is_checkpoint = false;
    for (const std::string& name : attribute_names) {
        hdf5::Handle attribute(H5Aopen(file.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
        hdf5::Handle type(H5Aget_type(attribute.get()), H5Tclose);
        if (H5Tget_class(type.get()) == H5T_FLOAT) {
            double value = 0;
            H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value);
            data.attributes[name] = value;
        } else if (H5Tget_class(type.get()) == H5T_STRING) {
            const std::size_t size = H5Tget_size(type.get());
            std::string text(size, '\0');
            // Read in the file's own string type (fixed length, UTF-8): HDF5 converts no
            // character sets.
            H5Aread(attribute.get(), type.get(), text.data());
            text.resize(text.find('\0') == std::string::npos ? text.size() : text.find('\0'));
            if (name == "format")
                is_checkpoint = text == format_name;
            else if (name == "case_yaml")
                data.case_yaml = text;
        }
    }
    if (!is_checkpoint)
        throw InputError(path + ": not a tubebed checkpoint (its format attribute is not '" +
                         std::string(format_name) + "')");
    return data;
}

} // namespace tubebed::io
