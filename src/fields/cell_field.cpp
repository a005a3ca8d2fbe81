// Halo refresh and global gathering of cell fields.
#include "fields/cell_field.hpp"

#include "core/error.hpp"

namespace tubebed::fields {

void exchange(const LocalMesh& mesh, ScalarField& field) {
    TUBEBED_ASSERT(field.size() == static_cast<std::size_t>(mesh.numLocal()));
    mesh.halo().exchange(std::span<Real>(field));
}

void exchange(const LocalMesh& mesh, VectorField& field) {
    TUBEBED_ASSERT(field.size() == static_cast<std::size_t>(mesh.numLocal()));
    mesh.halo().exchange(std::span<Vec3>(field));
}

void exchange(const LocalMesh& mesh, std::span<Real> values, int components) {
    mesh.halo().exchange(values, components);
}

std::vector<Real> gatherGlobal(const LocalMesh& mesh, std::span<const Real> field) {
    const auto owned = static_cast<std::size_t>(mesh.numOwned());
    TUBEBED_ASSERT(field.size() >= owned);
    const std::vector<double> values = mesh.comm().allgatherv(field.first(owned));
    const std::vector<std::int64_t> ids =
        mesh.comm().allgatherv(std::span<const std::int64_t>(mesh.cell_global.data(), owned));
    std::vector<Real> global(static_cast<std::size_t>(mesh.mesh().numCells()), 0.0);
    for (std::size_t i = 0; i < ids.size(); ++i)
        global[static_cast<std::size_t>(ids[i])] = values[i];
    return global;
}

std::vector<Vec3> gatherGlobal(const LocalMesh& mesh, std::span<const Vec3> field) {
    const auto owned = static_cast<std::size_t>(mesh.numOwned());
    TUBEBED_ASSERT(field.size() >= owned);
    std::vector<Real> flat(3 * owned);
    for (std::size_t c = 0; c < owned; ++c)
        for (int k = 0; k < 3; ++k)
            flat[3 * c + static_cast<std::size_t>(k)] = field[c][k];
    const std::vector<double> values = mesh.comm().allgatherv(std::span<const double>(flat));
    const std::vector<std::int64_t> ids =
        mesh.comm().allgatherv(std::span<const std::int64_t>(mesh.cell_global.data(), owned));
    std::vector<Vec3> global(static_cast<std::size_t>(mesh.mesh().numCells()), Vec3::Zero());
    for (std::size_t i = 0; i < ids.size(); ++i)
        global[static_cast<std::size_t>(ids[i])] =
            Vec3(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
    return global;
}

ScalarField localFromGlobal(const LocalMesh& mesh, std::span<const Real> global) {
    TUBEBED_ASSERT(global.size() == static_cast<std::size_t>(mesh.mesh().numCells()));
    ScalarField local(static_cast<std::size_t>(mesh.numLocal()));
    for (std::size_t c = 0; c < local.size(); ++c)
        local[c] = global[static_cast<std::size_t>(mesh.cell_global[c])];
    return local;
}

VectorField localFromGlobal(const LocalMesh& mesh, std::span<const Vec3> global) {
    TUBEBED_ASSERT(global.size() == static_cast<std::size_t>(mesh.mesh().numCells()));
    VectorField local(static_cast<std::size_t>(mesh.numLocal()));
    for (std::size_t c = 0; c < local.size(); ++c)
        local[c] = global[static_cast<std::size_t>(mesh.cell_global[c])];
    return local;
}

} // namespace tubebed::fields
