// Local cell view of the coupling: volumes and face diffusion coefficients (see cells.hpp).

#include "coupling/cells.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace tubebed::coupling {

Real faceCoefficient(const mesh::Mesh& mesh, GlobalId face) {
    const auto f = static_cast<std::size_t>(face);
    const Vec3& area = mesh.faceAreaVectors()[f];
    const Vec3 d = mesh.cellCentres()[static_cast<std::size_t>(mesh.neighbour()[f])] -
                   mesh.cellCentres()[static_cast<std::size_t>(mesh.owner()[f])];
    const Real ds = d.dot(area);
    if (!(ds > 0))
        throw InputError("coupling: face " + std::to_string(face) +
                         " has its neighbour centre behind it (d·S ≤ 0)");
    return area.squaredNorm() / ds;
}

namespace {

// Per cell, the largest face area, for the thickness bound.
std::vector<Real> largestFaceArea(const mesh::Mesh& mesh) {
    std::vector<Real> largest(static_cast<std::size_t>(mesh.numCells()), 0.0);
    for (GlobalId f = 0; f < mesh.numFaces(); ++f) {
        const Real a = mesh.faceAreaVectors()[static_cast<std::size_t>(f)].norm();
        auto& o = largest[static_cast<std::size_t>(mesh.owner()[static_cast<std::size_t>(f)])];
        o = std::max(o, a);
        if (mesh.isInternal(f)) {
            auto& n =
                largest[static_cast<std::size_t>(mesh.neighbour()[static_cast<std::size_t>(f)])];
            n = std::max(n, a);
        }
    }
    return largest;
}

Real minimumThickness(const mesh::Mesh& mesh) {
    const std::vector<Real> largest = largestFaceArea(mesh);
    Real thickness = std::numeric_limits<Real>::max();
    for (std::size_t c = 0; c < largest.size(); ++c)
        thickness = std::min(thickness, mesh.cellVolumes()[c] / largest[c]);
    return thickness;
}

} // namespace

CouplingCells::CouplingCells(const mesh::Mesh& mesh, const parallel::HaloPlan& plan)
    : mesh_(&mesh), plan_(&plan) {
    if (plan.depth() < 1)
        throw InternalError("coupling cells: the halo plan needs depth ≥ 1");
    const auto num_local = static_cast<std::size_t>(plan.numLocal());
    const auto num_owned = static_cast<std::size_t>(plan.numOwned());
    volume_.resize(num_local);
    for (std::size_t l = 0; l < num_local; ++l)
        volume_[l] =
            mesh.cellVolumes()[static_cast<std::size_t>(plan.globalOf(static_cast<LocalIndex>(l)))];

    global_diagonal_.assign(static_cast<std::size_t>(mesh.numCells()), 0.0);
    // Per owned cell: (neighbour global, coefficient), sorted by neighbour afterwards.
    std::vector<std::vector<std::pair<GlobalId, Real>>> rows(num_owned);
    for (GlobalId f = 0; f < mesh.numInternalFaces(); ++f) {
        const GlobalId o = mesh.owner()[static_cast<std::size_t>(f)];
        const GlobalId n = mesh.neighbour()[static_cast<std::size_t>(f)];
        const Real a = faceCoefficient(mesh, f);
        global_diagonal_[static_cast<std::size_t>(o)] += a;
        global_diagonal_[static_cast<std::size_t>(n)] += a;
        const LocalIndex lo = plan.localOf(o);
        const LocalIndex ln = plan.localOf(n);
        if (lo >= 0 && lo < plan.numOwned())
            rows[static_cast<std::size_t>(lo)].emplace_back(n, a);
        if (ln >= 0 && ln < plan.numOwned())
            rows[static_cast<std::size_t>(ln)].emplace_back(o, a);
    }
    face_start.assign(1, 0);
    for (auto& row : rows) {
        std::sort(row.begin(), row.end());
        for (const auto& [neighbour, a] : row) {
            const LocalIndex local = plan.localOf(neighbour);
            TUBEBED_ASSERT(local >= 0); // a depth-1 halo holds every face neighbour
            face_neighbour.push_back(local);
            face_coefficient.push_back(a);
        }
        face_start.push_back(static_cast<std::int32_t>(face_neighbour.size()));
    }
    min_thickness_ = minimumThickness(mesh);
}

int haloDepthFor(const mesh::Mesh& mesh, Real support_radius) {
    const Real thickness = minimumThickness(mesh);
    return static_cast<int>(std::ceil(std::max<Real>(support_radius, 0) / thickness)) + 1;
}

} // namespace tubebed::coupling
