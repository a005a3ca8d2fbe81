// The one table of void fraction models: name → model, and the factory that builds the chosen
// model from its settings. Adding a model: a struct in void_fraction.hpp (detail::Model), its
// weights in void_fraction.cpp, and one row here.

#include "core/error.hpp"
#include "coupling/void_fraction.hpp"

#include <algorithm>
#include <string>
#include <utility>

namespace tubebed::coupling {

const NameRegistry<VoidFractionModelKind>& voidFractionModels() {
    static const NameRegistry<VoidFractionModelKind> registry(
        "void fraction model",
        {
            {"diffusion", VoidFractionModelKind::diffusion,
             "sphere quadrature deposit + implicit diffusion filter, bandwidth in diameters "
             "(default)"},
            {"big_particle", VoidFractionModelKind::big_particle,
             "CFDEM bigParticle: equal shares over the cells whose centres lie within "
             "R·porosity^(1/3), clipped at alpha_min"},
            {"centroid", VoidFractionModelKind::centroid,
             "all volume in the cell holding the centre (fails when cells are smaller than "
             "particles; reported)"},
        });
    return registry;
}

namespace detail {

DiffusionModel::DiffusionModel(std::vector<Vec3> points) : unit_points(std::move(points)) {
    for (const Vec3& u : unit_points) {
        const std::array<Real, 2> xy = {u.x(), u.y()};
        auto section = std::find(section_offsets.begin(), section_offsets.end(), xy);
        section_of.push_back(static_cast<std::int32_t>(section - section_offsets.begin()));
        if (section == section_offsets.end())
            section_offsets.push_back(xy);
        auto axial = std::find(axial_offsets.begin(), axial_offsets.end(), u.z());
        axial_of.push_back(static_cast<std::int32_t>(axial - axial_offsets.begin()));
        if (axial == axial_offsets.end())
            axial_offsets.push_back(u.z());
    }
}

Model makeModel(const VoidFractionSettings& settings) {
    switch (settings.model) {
    case VoidFractionModelKind::centroid:
        return CentroidModel{};
    case VoidFractionModelKind::big_particle: {
        const BigParticleSettings& s = settings.big_particle;
        if (!(s.porosity >= 1) || !(s.alpha_min >= 0 && s.alpha_min < 1) ||
            s.max_cells_per_particle < 1)
            throw InputError("big_particle: needs porosity ≥ 1, alpha_min in [0, 1) and "
                             "max_cells_per_particle ≥ 1, got " +
                             std::to_string(s.porosity) + ", " + std::to_string(s.alpha_min) +
                             ", " + std::to_string(s.max_cells_per_particle));
        return BigParticleModel{s, sphereQuadrature(SphereQuadratureSpec{})};
    }
    case VoidFractionModelKind::diffusion:
        if (!(settings.reference_diameter > 0) || !(settings.diffusion.bandwidth_diameters >= 0))
            throw InputError("diffusion void fraction: needs a reference diameter > 0 and "
                             "bandwidth_diameters ≥ 0, got " +
                             std::to_string(settings.reference_diameter) + " and " +
                             std::to_string(settings.diffusion.bandwidth_diameters));
        return DiffusionModel{sphereQuadrature(settings.diffusion.quadrature)};
    }
    throw InternalError("void fraction: unknown model");
}

} // namespace detail
} // namespace tubebed::coupling
