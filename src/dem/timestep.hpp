#pragma once
// The start-up check of the DEM step (docs/models.md 3.3). What decides is the
// resolution of a contact: the Hertz contact time at the largest expected impact speed,
//   T_H = 2.87 (m*²/(R* Y*² v_max))^{1/5},
// for every species pair and every species–wall pair. A step longer than
// time_step_fraction · min T_H (0.02 by default, see settings.hpp) is refused (InputError with
// the table and the largest allowed step) unless accept_long_time_step is set. The Rayleigh
// time of each species,
//   T_R = π R √(ρ/G)/(0.1631ν + 0.8766),  G = Y/(2(1+ν)),
// is reported alongside but does not decide: it bounds surface waves in quasi-static packs and
// would forbid steps that resolve every contact well (tests/unit/dem measure that).

#include "dem/settings.hpp"

#include <string>
#include <vector>

namespace tubebed::dem {

struct TimeStepEntry {
    std::string pair; // "alumina–aluminum", "aluminum–tube wall", ...
    Real hertz_time = 0;
    Real step_over_hertz = 0;
};

struct TimeStepReport {
    std::vector<TimeStepEntry> entries;
    std::vector<std::string> species_names;
    std::vector<Real> rayleigh_times; // per species
    Real step = 0;
    Real fraction = 0;
    Real min_hertz_time = 0;
    Real min_rayleigh_time = 0;
    Real largest_allowed_step = 0; // fraction · min_hertz_time
    bool within_limit = true;

    std::string format() const;
};

// Hertz contact time (s) of a pair at impact speed v.
Real hertzContactTime(Real effective_mass, Real effective_radius, Real effective_youngs,
                      Real impact_speed);
Real rayleighTime(Real radius, Real density, Real youngs_modulus, Real poisson_ratio);

// Builds the report; no throwing.
TimeStepReport timeStepReport(const DemSettings& settings);
// Builds the report and throws InputError (with the report) if the step is too long and the
// settings do not accept it.
TimeStepReport checkTimeStep(const DemSettings& settings);

} // namespace tubebed::dem
