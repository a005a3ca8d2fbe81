#pragma once
// Shared set-up of the DEM tests: the paper's two species (Cúñez & Franklin 2020) and a few
// collision functions that drive DemSystem on a single rank.

#include "dem/dem_system.hpp"
#include "dem/settings.hpp"
#include "particles/store.hpp"

#include <vector>

namespace tubebed::testing {

inline dem::SpeciesSettings alumina() {
    dem::SpeciesSettings s;
    s.name = "alumina";
    s.diameter = 6.0e-3;
    s.density = 3690;
    s.material = {3.0e11, 0.21, 0.5, 0.5, 0};
    s.drag_coefficient = 5.97e-3;
    return s;
}

inline dem::SpeciesSettings aluminum() {
    dem::SpeciesSettings s;
    s.name = "aluminum";
    s.diameter = 4.8e-3;
    s.density = 2760;
    s.material = {7.1e10, 0.34, 0.5, 0.5, 0};
    s.drag_coefficient = 0.335 * 5.97e-3;
    return s;
}

// The two species, no gravity, the default step fraction of the shortest Hertz time.
inline dem::DemSettings paperSettings(Real restitution, Real friction) {
    dem::DemSettings s;
    s.species = {alumina(), aluminum()};
    for (auto& sp : s.species) {
        sp.material.restitution = restitution;
        sp.material.friction = friction;
    }
    s.gravity = Vec3::Zero();
    s.time_step = s.time_step_fraction * dem::timeStepReport(s).min_hertz_time;
    return s;
}

inline particles::NewParticle particleOf(const dem::DemSettings& s, int species, GlobalId id,
                                         const Vec3& x, const Vec3& v) {
    const auto& sp = s.species[static_cast<std::size_t>(species - 1)];
    particles::NewParticle p;
    p.id = id;
    p.species = species;
    p.radius = sp.radius();
    p.mass = sp.mass();
    p.inertia = sp.inertia();
    p.position = x;
    p.velocity = v;
    return p;
}

} // namespace tubebed::testing
