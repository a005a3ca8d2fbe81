#pragma once
// Plain serial HDF5 reading for the io tests: the tests read the files back with the library
// itself, independently of the writers' code.

#include <cstdint>
#include <hdf5.h>
#include <stdexcept>
#include <string>
#include <vector>

namespace tubebed::testing {

#if H5_VERSION_GE(1, 12, 0)
using LinkInfo = H5L_info2_t;
#else
using LinkInfo = H5L_info_t;
#endif

class H5File {
public:
    explicit H5File(const std::string& path) : path_(path) {
        id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        if (id_ < 0)
            throw std::runtime_error("cannot open " + path);
    }
    H5File(const H5File&) = delete;
    H5File& operator=(const H5File&) = delete;
    ~H5File() { H5Fclose(id_); }
    hid_t id() const { return id_; }

    bool exists(const std::string& object) const {
        return H5Lexists(id_, object.c_str(), H5P_DEFAULT) > 0;
    }

    // Dimensions of a dataset.
    std::vector<hsize_t> shape(const std::string& dataset) const {
        const hid_t set = open(dataset);
        const hid_t space = H5Dget_space(set);
        std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
        H5Sget_simple_extent_dims(space, dims.data(), nullptr);
        H5Sclose(space);
        H5Dclose(set);
        return dims;
    }

    template <typename T>
    std::vector<T> read(const std::string& dataset, hid_t memory_type) const {
        std::size_t count = 1;
        for (hsize_t d : shape(dataset))
            count *= static_cast<std::size_t>(d);
        std::vector<T> values(count);
        const hid_t set = open(dataset);
        const herr_t status =
            count == 0 ? 0
                       : H5Dread(set, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
        H5Dclose(set);
        if (status < 0)
            throw std::runtime_error("cannot read " + dataset + " in " + path_);
        return values;
    }
    std::vector<double> readDoubles(const std::string& d) const {
        return read<double>(d, H5T_NATIVE_DOUBLE);
    }
    std::vector<std::int64_t> readInt64(const std::string& d) const {
        return read<std::int64_t>(d, H5T_NATIVE_INT64);
    }
    std::vector<std::int32_t> readInt32(const std::string& d) const {
        return read<std::int32_t>(d, H5T_NATIVE_INT32);
    }

    bool hasAttribute(const std::string& object, const std::string& name) const {
        return H5Aexists_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
    }
    double doubleAttribute(const std::string& object, const std::string& name) const {
        double value = 0;
        const hid_t attribute =
            H5Aopen_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
        const herr_t status = H5Aread(attribute, H5T_NATIVE_DOUBLE, &value);
        H5Aclose(attribute);
        if (status < 0)
            throw std::runtime_error("cannot read attribute " + name + " of " + object);
        return value;
    }
    std::string stringAttribute(const std::string& object, const std::string& name) const {
        const hid_t attribute =
            H5Aopen_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
        const hid_t type = H5Aget_type(attribute);
        std::string value(H5Tget_size(type), '\0');
        const herr_t status = H5Aread(attribute, type, value.data());
        H5Tclose(type);
        H5Aclose(attribute);
        if (status < 0)
            throw std::runtime_error("cannot read attribute " + name + " of " + object);
        value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
        return value;
    }

    // Names of the objects directly in a group, sorted.
    std::vector<std::string> members(const std::string& group) const {
        std::vector<std::string> names;
        H5Literate_by_name(
            id_, group.c_str(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
            [](hid_t, const char* name, const LinkInfo*, void* data) -> herr_t {
                static_cast<std::vector<std::string>*>(data)->push_back(name);
                return 0;
            },
            &names, H5P_DEFAULT);
        return names;
    }

private:
    hid_t open(const std::string& dataset) const {
        const hid_t set = H5Dopen2(id_, dataset.c_str(), H5P_DEFAULT);
        if (set < 0)
            throw std::runtime_error("no dataset " + dataset + " in " + path_);
        return set;
    }

    std::string path_;
    hid_t id_ = -1;
};

} // namespace tubebed::testing
