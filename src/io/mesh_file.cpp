// Mesh file reading and writing with the HDF5 C API. The reader rebuilds the mesh from points,
// cells and the extrusion (the face data are derived, not trusted) and then checks that the
// stored faces and patches agree, so a file edited by hand cannot silently disagree with itself.

#include "io/mesh_file.hpp"

#include "core/error.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <hdf5.h>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace tubebed::io {
namespace {

constexpr const char* format_name = "tubebed-mesh";

// Owns an HDF5 identifier and closes it with the matching function.
class Handle {
public:
    Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() {
        if (id_ >= 0)
            close_(id_);
    }
    hid_t get() const { return id_; }
    bool valid() const { return id_ >= 0; }

private:
    hid_t id_;
    herr_t (*close_)(hid_t);
};

// HDF5 prints its error stack by default; our errors say what failed in one line instead.
class SilenceHdf5Errors {
public:
    SilenceHdf5Errors() {
        H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    SilenceHdf5Errors(const SilenceHdf5Errors&) = delete;
    SilenceHdf5Errors& operator=(const SilenceHdf5Errors&) = delete;
    ~SilenceHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }

private:
    H5E_auto2_t function_ = nullptr;
    void* data_ = nullptr;
};

class FileError {
public:
    explicit FileError(std::string path) : path_(std::move(path)) {}
    [[noreturn]] void operator()(const std::string& reason) const {
        throw InputError("mesh file '" + path_ + "': " + reason);
    }

private:
    std::string path_;
};

template <typename T>
hid_t memoryType();
template <>
hid_t memoryType<double>() {
    return H5T_NATIVE_DOUBLE;
}
template <>
hid_t memoryType<std::int64_t>() {
    return H5T_NATIVE_INT64;
}
template <typename T>
hid_t fileType();
template <>
hid_t fileType<double>() {
    return H5T_IEEE_F64LE;
}
template <>
hid_t fileType<std::int64_t>() {
    return H5T_STD_I64LE;
}

// ---------------------------------------------------------------- writing

template <typename T>
void writeDataset(hid_t location, const char* name, const std::vector<T>& data, hsize_t columns,
                  const FileError& fail) {
    const std::array<hsize_t, 2> dims = {columns > 0 ? data.size() / columns : data.size(),
                                         columns};
    Handle space(H5Screate_simple(columns > 0 ? 2 : 1, dims.data(), nullptr), H5Sclose);
    Handle dataset(H5Dcreate2(location, name, fileType<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                              H5P_DEFAULT),
                   H5Dclose);
    if (!dataset.valid() ||
        H5Dwrite(dataset.get(), memoryType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
        fail(std::string("cannot write dataset ") + name);
}

template <typename T>
void writeAttribute(hid_t location, const char* name, const std::vector<T>& values, bool scalar,
                    const FileError& fail) {
    const hsize_t count = values.size();
    Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), H5Sclose);
    Handle attribute(
        H5Acreate2(location, name, fileType<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (!attribute.valid() || H5Awrite(attribute.get(), memoryType<T>(), values.data()) < 0)
        fail(std::string("cannot write attribute ") + name);
}

void writeStringAttribute(hid_t location, const char* name, const std::string& value,
                          const FileError& fail) {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), value.size() + 1);
    H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attribute(H5Acreate2(location, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                     H5Aclose);
    if (!attribute.valid() || H5Awrite(attribute.get(), type.get(), value.c_str()) < 0)
        fail(std::string("cannot write attribute ") + name);
}

// ---------------------------------------------------------------- reading

template <typename T>
std::vector<T> readDataset(hid_t file, const char* name, hsize_t columns, const FileError& fail) {
    if (H5Lexists(file, name, H5P_DEFAULT) <= 0)
        fail(std::string("missing dataset ") + name);
    Handle dataset(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
    if (!dataset.valid())
        fail(std::string("cannot open dataset ") + name);
    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    std::array<hsize_t, 2> dims = {0, 0};
    if (rank != (columns > 0 ? 2 : 1) ||
        H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0 ||
        (columns > 0 && dims[1] != columns))
        fail(std::string("dataset ") + name + " must have shape " +
             (columns > 0 ? "(N, " + std::to_string(columns) + ")" : "(N,)"));
    std::vector<T> data(static_cast<std::size_t>(dims[0] * (columns > 0 ? columns : 1)));
    if (!data.empty() &&
        H5Dread(dataset.get(), memoryType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
        fail(std::string("cannot read dataset ") + name + " as " +
             (std::is_same_v<T, double> ? "float64" : "int64"));
    return data;
}

template <typename T>
std::vector<T> readAttribute(hid_t location, const char* object, const char* name,
                             const FileError& fail) {
    const std::string where = std::string(object) + " attribute " + name;
    if (H5Aexists_by_name(location, object, name, H5P_DEFAULT) <= 0)
        fail("missing " + where);
    Handle attribute(H5Aopen_by_name(location, object, name, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    Handle space(H5Aget_space(attribute.get()), H5Sclose);
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    if (count < 1)
        fail("empty " + where);
    std::vector<T> values(static_cast<std::size_t>(count));
    if (H5Aread(attribute.get(), memoryType<T>(), values.data()) < 0)
        fail("cannot read " + where);
    return values;
}

std::string readStringAttribute(hid_t location, const char* name, const FileError& fail) {
    if (H5Aexists(location, name) <= 0)
        fail(std::string("missing attribute ") + name + " (not a tubebed mesh file)");
    Handle attribute(H5Aopen(location, name, H5P_DEFAULT), H5Aclose);
    Handle type(H5Aget_type(attribute.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
        fail(std::string("attribute ") + name + " is not a fixed-length string");
    std::string value(H5Tget_size(type.get()), '\0');
    if (H5Aread(attribute.get(), type.get(), value.data()) < 0)
        fail(std::string("cannot read attribute ") + name);
    value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
    return value;
}

const char* patchPath(mesh::Patch patch) {
    switch (patch) {
    case mesh::Patch::inlet:
        return "/patches/inlet";
    case mesh::Patch::outlet:
        return "/patches/outlet";
    case mesh::Patch::wall:
        return "/patches/wall";
    }
    return "";
}

} // namespace

void writeMeshFile(const std::string& path, const mesh::Mesh& mesh) {
    const FileError fail(path);
    const SilenceHdf5Errors quiet;
    Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.valid())
        fail("cannot create the file");

    writeStringAttribute(file.get(), "format", format_name, fail);
    writeAttribute<std::int64_t>(file.get(), "format_version", {mesh_file_format_version}, true,
                                 fail);
    writeAttribute<std::int64_t>(file.get(), "cells_per_layer", {mesh.cellsPerLayer()}, true, fail);
    writeAttribute<double>(file.get(), "layer_z", mesh.layerZ(), false, fail);

    std::vector<double> points;
    points.reserve(3 * mesh.points().size());
    for (const Vec3& p : mesh.points())
        points.insert(points.end(), {p.x(), p.y(), p.z()});
    writeDataset(file.get(), "points", points, 3, fail);
    writeDataset(file.get(), "cells", mesh.cellVertices(), 8, fail);

    Handle faces(H5Gcreate2(file.get(), "faces", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!faces.valid())
        fail("cannot create group /faces");
    writeDataset(faces.get(), "owner", mesh.owner(), 0, fail);
    writeDataset(faces.get(), "neighbour", mesh.neighbour(), 0, fail);
    writeDataset(faces.get(), "vertices", mesh.faceVertices(), 4, fail);

    Handle patches(H5Gcreate2(file.get(), "patches", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Gclose);
    if (!patches.valid())
        fail("cannot create group /patches");
    for (int p = 0; p < mesh::num_patches; ++p) {
        const auto patch = static_cast<mesh::Patch>(p);
        const std::string name(mesh::patchName(patch));
        Handle group(H5Gcreate2(patches.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                     H5Gclose);
        if (!group.valid())
            fail("cannot create group /patches/" + name);
        const mesh::PatchRange range = mesh.patchRange(patch);
        writeAttribute<std::int64_t>(group.get(), "start", {range.start}, true, fail);
        writeAttribute<std::int64_t>(group.get(), "count", {range.count}, true, fail);
    }
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0)
        fail("cannot flush the file");
}

mesh::Mesh readMeshFile(const std::string& path) {
    const FileError fail(path);
    std::error_code error;
    if (!std::filesystem::is_regular_file(path, error))
        fail("no such file");
    const SilenceHdf5Errors quiet;
#if H5_VERSION_GE(1, 12, 0)
    const htri_t is_hdf5 = H5Fis_accessible(path.c_str(), H5P_DEFAULT);
#else
    const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
#endif
    if (is_hdf5 <= 0)
        fail("not an HDF5 file");
    Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.valid())
        fail("cannot open the file");

    const std::string format = readStringAttribute(file.get(), "format", fail);
    if (format != format_name)
        fail("format is '" + format + "', not '" + format_name + "'");
    const auto version = readAttribute<std::int64_t>(file.get(), "/", "format_version", fail);
    if (version.front() != mesh_file_format_version)
        fail("format version " + std::to_string(version.front()) + " (this build reads version " +
             std::to_string(mesh_file_format_version) + ")");
    const auto cells_per_layer =
        readAttribute<std::int64_t>(file.get(), "/", "cells_per_layer", fail);
    std::vector<double> layer_z = readAttribute<double>(file.get(), "/", "layer_z", fail);

    const std::vector<double> coordinates = readDataset<double>(file.get(), "/points", 3, fail);
    std::vector<Vec3> points(coordinates.size() / 3);
    for (std::size_t i = 0; i < points.size(); ++i)
        points[i] = Vec3(coordinates[3 * i], coordinates[3 * i + 1], coordinates[3 * i + 2]);
    std::vector<std::int64_t> cells = readDataset<std::int64_t>(file.get(), "/cells", 8, fail);

    std::optional<mesh::Mesh> built;
    try {
        built.emplace(std::move(points), std::move(cells), cells_per_layer.front(),
                      std::move(layer_z));
    } catch (const InputError& mesh_error) {
        fail(mesh_error.what());
    }
    const mesh::Mesh& mesh = *built;

    if (readDataset<std::int64_t>(file.get(), "/faces/owner", 0, fail) != mesh.owner())
        fail("/faces/owner does not match the faces of /cells");
    if (readDataset<std::int64_t>(file.get(), "/faces/neighbour", 0, fail) != mesh.neighbour())
        fail("/faces/neighbour does not match the faces of /cells");
    if (readDataset<std::int64_t>(file.get(), "/faces/vertices", 4, fail) != mesh.faceVertices())
        fail("/faces/vertices does not match the faces of /cells");
    for (int p = 0; p < mesh::num_patches; ++p) {
        const auto patch = static_cast<mesh::Patch>(p);
        const mesh::PatchRange range = mesh.patchRange(patch);
        const auto start = readAttribute<std::int64_t>(file.get(), patchPath(patch), "start", fail);
        const auto count = readAttribute<std::int64_t>(file.get(), patchPath(patch), "count", fail);
        if (start.front() != range.start || count.front() != range.count)
            fail(std::string(patchPath(patch)) + " does not match the boundary faces of /cells");
    }
    return std::move(built).value();
}

} // namespace tubebed::io
