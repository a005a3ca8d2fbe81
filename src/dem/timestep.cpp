// Time-step check: Hertz contact times per pair, Rayleigh times per species.
#include "dem/timestep.hpp"

#include "core/error.hpp"
#include "dem/contact/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace tubebed::dem {

Real hertzContactTime(Real effective_mass, Real effective_radius, Real effective_youngs,
                      Real impact_speed) {
    return 2.87 *
           std::pow(effective_mass * effective_mass /
                        (effective_radius * effective_youngs * effective_youngs * impact_speed),
                    0.2);
}

Real rayleighTime(Real radius, Real density, Real youngs_modulus, Real poisson_ratio) {
    const Real shear_modulus = youngs_modulus / (2 * (1 + poisson_ratio));
    return constants::pi * radius * std::sqrt(density / shear_modulus) /
           (0.1631 * poisson_ratio + 0.8766);
}

namespace {
std::string speciesName(const DemSettings& s, std::size_t i) {
    return s.species[i].name.empty() ? "species " + std::to_string(i + 1) : s.species[i].name;
}
} // namespace

TimeStepReport timeStepReport(const DemSettings& settings) {
    TimeStepReport report;
    report.step = settings.time_step;
    report.fraction = settings.time_step_fraction;
    report.min_hertz_time = std::numeric_limits<Real>::infinity();
    report.min_rayleigh_time = std::numeric_limits<Real>::infinity();
    const auto& sp = settings.species;
    const Real v = settings.max_impact_speed;
    auto add = [&](std::string pair, Real m, Real r, Real youngs) {
        const Real t = hertzContactTime(m, r, youngs, v);
        report.entries.push_back({std::move(pair), t, settings.time_step / t});
        report.min_hertz_time = std::min(report.min_hertz_time, t);
    };
    for (std::size_t i = 0; i < sp.size(); ++i) {
        report.species_names.push_back(speciesName(settings, i));
        const auto& a = sp[i];
        const Real tr = rayleighTime(a.radius(), a.density, a.material.youngs_modulus,
                                     a.material.poisson_ratio);
        report.rayleigh_times.push_back(tr);
        report.min_rayleigh_time = std::min(report.min_rayleigh_time, tr);
        for (std::size_t j = i; j < sp.size(); ++j) {
            const auto& b = sp[j];
            const auto pm =
                combineMaterials(a.material.youngs_modulus, a.material.poisson_ratio,
                                 b.material.youngs_modulus, b.material.poisson_ratio, 1, 0, 0);
            add(speciesName(settings, i) + "–" + speciesName(settings, j),
                a.mass() * b.mass() / (a.mass() + b.mass()),
                a.radius() * b.radius() / (a.radius() + b.radius()), pm.effective_youngs);
        }
        const std::pair<const char*, const std::optional<MaterialSettings>*> walls[] = {
            {"tube wall", &settings.walls.tube},
            {"bottom wall", &settings.walls.bottom},
            {"top wall", &settings.walls.top}};
        for (const auto& [wall_name, wall] : walls) {
            const MaterialSettings& w = wall->has_value() ? **wall : a.material;
            const auto pm = combineMaterials(a.material.youngs_modulus, a.material.poisson_ratio,
                                             w.youngs_modulus, w.poisson_ratio, 1, 0, 0);
            add(speciesName(settings, i) + "–" + wall_name, a.mass(), a.radius(),
                pm.effective_youngs);
        }
    }
    report.largest_allowed_step = settings.time_step_fraction * report.min_hertz_time;
    report.within_limit = settings.time_step <= report.largest_allowed_step;
    return report;
}

std::string TimeStepReport::format() const {
    std::ostringstream out;
    out.precision(3);
    out << "DEM step " << step << " s; Hertz contact times at the largest impact speed:";
    for (const auto& e : entries)
        out << "\n  " << e.pair << ": T_H = " << e.hertz_time
            << " s, dt/T_H = " << e.step_over_hertz;
    for (std::size_t i = 0; i < rayleigh_times.size(); ++i)
        out << "\n  " << species_names[i] << ": Rayleigh time T_R = " << rayleigh_times[i]
            << " s, dt/T_R = " << step / rayleigh_times[i] << " (reported, does not decide)";
    out << "\n  largest allowed step: " << fraction << " x " << min_hertz_time
        << " s = " << largest_allowed_step << " s";
    return out.str();
}

TimeStepReport checkTimeStep(const DemSettings& settings) {
    TimeStepReport report = timeStepReport(settings);
    if (!report.within_limit && !settings.accept_long_time_step)
        throw InputError("the DEM step " + std::to_string(settings.time_step) +
                         " s is longer than time_step_fraction x the shortest Hertz contact "
                         "time (set accept_long_time_step to run anyway):\n" +
                         report.format());
    return report;
}

} // namespace tubebed::dem
