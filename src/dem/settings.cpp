// Range checks of the DEM settings.
#include "dem/settings.hpp"

#include "core/error.hpp"
#include "dem/contact_registry.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace tubebed::dem {

namespace {

void require(bool ok, const std::string& what) {
    if (!ok)
        throw InputError("DEM setting out of range: " + what);
}

void checkMaterial(const MaterialSettings& m, const std::string& where) {
    require(m.youngs_modulus > 0, where + ".youngs_modulus must be > 0 Pa");
    require(m.poisson_ratio > -1 && m.poisson_ratio < 0.5,
            where + ".poisson_ratio must lie in (-1, 0.5)");
    require(m.restitution > 0 && m.restitution <= 1, where + ".restitution must lie in (0, 1]");
    require(m.friction >= 0, where + ".friction must be >= 0");
    require(m.rolling_friction >= 0, where + ".rolling_friction must be >= 0");
}

} // namespace

void DemSettings::validate() const {
    require(!species.empty(), "at least one species is needed");
    for (std::size_t i = 0; i < species.size(); ++i) {
        const auto& s = species[i];
        const std::string where = "species[" + std::to_string(i + 1) + "]";
        require(s.diameter > 0, where + ".diameter must be > 0 m");
        require(s.density > 0, where + ".density must be > 0 kg/m^3");
        require(s.added_mass_coefficient >= 0, where + ".added_mass_coefficient must be >= 0");
        require(s.drag_coefficient >= 0, where + ".drag_coefficient must be >= 0 N s/m");
        checkMaterial(s.material, where + ".material");
    }
    if (walls.tube)
        checkMaterial(*walls.tube, "walls.tube");
    if (walls.bottom)
        checkMaterial(*walls.bottom, "walls.bottom");
    if (walls.top)
        checkMaterial(*walls.top, "walls.top");
    makeContactLaw(contact_model);
    makeRollingLaw(rolling_model);
    require(time_step > 0 && std::isfinite(time_step), "time_step must be > 0 s");
    require(skin > 0, "skin must be > 0 m");
    require(max_impact_speed > 0, "max_impact_speed must be > 0 m/s");
    require(time_step_fraction > 0 && time_step_fraction <= 1,
            "time_step_fraction must lie in (0, 1]");
    require(gravity.allFinite(), "gravity must be finite");
    require(fluid_density >= 0, "fluid_density must be >= 0 kg/m^3");
    require(overlap_guard_fraction > 0 && overlap_guard_fraction < 1,
            "overlap_guard_fraction must lie in (0, 1)");
    require(impact_guard_fraction > 0 && impact_guard_fraction <= 1,
            "impact_guard_fraction must lie in (0, 1]");
    for (std::size_t b = 0; b < insertion.batches.size(); ++b) {
        const auto& batch = insertion.batches[b];
        const std::string where = "insertion.batches[" + std::to_string(b + 1) + "]";
        require(batch.species >= 1 && batch.species <= static_cast<int>(species.size()),
                where + ".species must name a species (1.." + std::to_string(species.size()) + ")");
        require(batch.count >= 0, where + ".count must be >= 0");
        require(batch.z_max > batch.z_min, where + ".z_max must exceed z_min");
    }
}

Real DemSettings::largestRadius() const {
    Real r = 0;
    for (const auto& s : species)
        r = std::max(r, s.radius());
    return r;
}

} // namespace tubebed::dem
