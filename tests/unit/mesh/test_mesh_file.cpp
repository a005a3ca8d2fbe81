// Mesh file: a round trip gives identical arrays; missing, foreign and inconsistent files give
// an InputError naming the file and the reason. (The corrupt files are made with the HDF5 API.)

#include "core/error.hpp"
#include "io/mesh_file.hpp"
#include "mesh/ogrid.hpp"
#include "stock_specs.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <string>

using namespace tubebed;
using namespace tubebed::mesh;

namespace {

std::string scratchPath(const std::string& name) {
    const auto folder = std::filesystem::path(TUBEBED_BINARY_DIR) / "test-scratch";
    std::filesystem::create_directories(folder);
    return (folder / name).string();
}

// The InputError message of reading `path`, or "" if it read fine.
std::string readError(const std::string& path) {
    try {
        io::readMeshFile(path);
    } catch (const InputError& error) {
        return error.what();
    }
    return "";
}

void expectSameArrays(const Mesh& a, const Mesh& b) {
    EXPECT_EQ(a.points(), b.points());
    EXPECT_EQ(a.cellVertices(), b.cellVertices());
    EXPECT_EQ(a.cellsPerLayer(), b.cellsPerLayer());
    EXPECT_EQ(a.layerZ(), b.layerZ());
    EXPECT_EQ(a.owner(), b.owner());
    EXPECT_EQ(a.neighbour(), b.neighbour());
    EXPECT_EQ(a.faceVertices(), b.faceVertices());
    for (int p = 0; p < num_patches; ++p) {
        EXPECT_EQ(a.patchRange(static_cast<Patch>(p)).start,
                  b.patchRange(static_cast<Patch>(p)).start);
        EXPECT_EQ(a.patchRange(static_cast<Patch>(p)).count,
                  b.patchRange(static_cast<Patch>(p)).count);
    }
    // Derived from bit-identical input by the same code: bit-identical.
    EXPECT_EQ(a.cellVolumes(), b.cellVolumes());
    EXPECT_EQ(a.cellCentres(), b.cellCentres());
    EXPECT_EQ(a.faceAreaVectors(), b.faceAreaVectors());
    EXPECT_EQ(a.adjacency(), b.adjacency());
}

} // namespace

TEST(MeshFile, RoundTripGivesIdenticalArrays) {
    for (const OGridSpec& spec : {stock::gradedTube(), stock::tube4k()}) {
        const Mesh original = buildOGrid(spec);
        const std::string path = scratchPath("roundtrip.h5");
        io::writeMeshFile(path, original);
        expectSameArrays(original, io::readMeshFile(path));
    }
}

TEST(MeshFile, MissingAndForeignFilesAreInputErrors) {
    const std::string missing = scratchPath("no-such-mesh.h5");
    std::filesystem::remove(missing);
    const std::string message = readError(missing);
    EXPECT_NE(message.find(missing), std::string::npos) << message;
    EXPECT_NE(message.find("no such file"), std::string::npos) << message;

    const std::string text = scratchPath("not-hdf5.h5");
    std::ofstream(text) << "points: []\n";
    EXPECT_NE(readError(text).find("not an HDF5 file"), std::string::npos) << readError(text);

    EXPECT_THROW(
        io::writeMeshFile(scratchPath("no-such-folder/x.h5"), buildOGrid(stock::gradedTube())),
        InputError);
}

TEST(MeshFile, InconsistentFilesAreInputErrors) {
    const Mesh mesh = buildOGrid(stock::gradedTube());
    const std::string path = scratchPath("corrupt.h5");

    // One owner entry changed: the stored faces no longer match the cells.
    io::writeMeshFile(path, mesh);
    {
        const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        const hid_t dataset = H5Dopen2(file, "/faces/owner", H5P_DEFAULT);
        std::vector<std::int64_t> owner = mesh.owner();
        owner[3] += 1;
        H5Dwrite(dataset, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, owner.data());
        H5Dclose(dataset);
        H5Fclose(file);
    }
    EXPECT_NE(readError(path).find("/faces/owner does not match"), std::string::npos)
        << readError(path);

    // A point moved: the cells are no longer an extrusion; the mesh error names the file.
    io::writeMeshFile(path, mesh);
    {
        const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        const hid_t dataset = H5Dopen2(file, "/points", H5P_DEFAULT);
        std::vector<double> points;
        for (const Vec3& p : mesh.points())
            points.insert(points.end(), {p.x(), p.y(), p.z()});
        points[3 * (points.size() / 3 - 1)] += 1e-3;
        H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, points.data());
        H5Dclose(dataset);
        H5Fclose(file);
    }
    const std::string moved = readError(path);
    EXPECT_NE(moved.find(path), std::string::npos) << moved;
    EXPECT_NE(moved.find("not the extrusion"), std::string::npos) << moved;

    // Another version of the format.
    io::writeMeshFile(path, mesh);
    {
        const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        const hid_t attribute = H5Aopen(file, "format_version", H5P_DEFAULT);
        const std::int64_t version = 99;
        H5Awrite(attribute, H5T_NATIVE_INT64, &version);
        H5Aclose(attribute);
        H5Fclose(file);
    }
    EXPECT_NE(readError(path).find("format version 99"), std::string::npos) << readError(path);

    // A dataset missing.
    io::writeMeshFile(path, mesh);
    {
        const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        H5Ldelete(file, "/cells", H5P_DEFAULT);
        H5Fclose(file);
    }
    EXPECT_NE(readError(path).find("missing dataset /cells"), std::string::npos) << readError(path);
}
