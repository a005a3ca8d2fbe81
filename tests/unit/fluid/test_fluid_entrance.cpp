// Validation 2: entrance flow at Re_D = 3481 (Ū = 0.137 m/s, water, laminar, ε = 1) from a
// plug start, Δt = 5e-4 s for 2 s, on the 4 000-cell tube (the 32 000-cell tube takes about a
// minute here; jobs/bench/README.md has its comparison). The laminar entry length (≈ 4 m) is
// far longer than the tube, so the flow keeps developing: the inlet pressure and u_z on the
// axis at z = 0.1, 0.2, 0.4 m are compared with pisoFoam on the same mesh and settings
// (data/pisofoam_entrance_4k.txt, made by jobs/bench/peers/pisofoam_tube.sh) every 0.1 s.
#include "fluid_case.hpp"

#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <string>

using namespace tubebed;

namespace {

struct Sample {
    Real t = 0, p_inlet = 0;
    std::array<Real, 3> uz{};
};

std::vector<Sample> readReference() {
    std::ifstream in(std::string(TUBEBED_SOURCE_DIR) +
                     "/tests/unit/fluid/data/pisofoam_entrance_4k.txt");
    std::vector<Sample> samples;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#')
            continue;
        std::istringstream fields(line);
        Sample s;
        fields >> s.t >> s.p_inlet >> s.uz[0] >> s.uz[1] >> s.uz[2];
        samples.push_back(s);
    }
    return samples;
}

mesh::OGridSpec tube4k() {
    mesh::OGridSpec spec;
    spec.diameter = 0.0254;
    spec.length = 0.45;
    spec.core_cells = 4;
    spec.radial_cells = 4;
    spec.axial_layers = 50;
    return spec;
}

} // namespace

TEST(FluidEntrance, AgainstPisoFoam) {
    const std::vector<Sample> reference = readReference();
    ASSERT_EQ(reference.size(), 200u) << "reference data missing";
    fluid::FluidSettings settings;                         // the peer's tolerances and step
    settings.convection = fluid::ConvectionScheme::linear; // as the peer's Gauss linear
    fluidcase::FluidCase c(tube4k(), settings);
    c.solver->setVelocity(
        fields::VectorField(static_cast<std::size_t>(c.local->numLocal()), Vec3(0, 0, 0.137)));
    std::array<LocalIndex, 3> probe{};
    const Real probe_z[3] = {0.1, 0.2, 0.4};
    for (int k = 0; k < 3; ++k) {
        const GlobalId cell = c.mesh->locate(Vec3(1e-7, 1e-7, probe_z[k]));
        probe[static_cast<std::size_t>(k)] = c.plan->localOf(cell);
        if (probe[static_cast<std::size_t>(k)] >= c.local->numOwned())
            probe[static_cast<std::size_t>(k)] = -1;
    }
    Real worst_p = 0, worst_u = 0, worst_mass = 0, last_inlet_pressure = 0;
    std::size_t next = 0;
    for (int s = 1; s <= 4000; ++s) {
        const fluid::StepReport report = c.solver->step();
        worst_mass = std::max(worst_mass, std::abs(report.mass_imbalance));
        last_inlet_pressure = report.inlet_pressure;
        if (s % 20 != 0)
            continue;
        const Sample& ref = reference[next++];
        ASSERT_NEAR(ref.t, report.time, 1e-9);
        std::array<double, 3> uz{};
        for (std::size_t k = 0; k < 3; ++k)
            if (probe[k] >= 0)
                uz[k] = c.solver->velocity()[static_cast<std::size_t>(probe[k])].z();
        c.local->comm().sumInPlace(uz);
        if (s % 200 != 0)
            continue; // compare every 0.1 s
        const Real dp = std::abs(report.inlet_pressure - ref.p_inlet) / ref.p_inlet;
        worst_p = std::max(worst_p, dp);
        for (std::size_t k = 0; k < 3; ++k)
            worst_u = std::max(worst_u, std::abs(uz[k] - ref.uz[k]) / ref.uz[k]);
        if (s % 1000 == 0)
            logInfo() << "entrance t " << report.time << ": p_inlet " << report.inlet_pressure
                      << " Pa (pisoFoam " << ref.p_inlet << "), u_z " << uz[0] << " " << uz[1]
                      << " " << uz[2] << " (pisoFoam " << ref.uz[0] << " " << ref.uz[1] << " "
                      << ref.uz[2] << ")";
    }
    logInfo() << "entrance: largest difference to pisoFoam over t = 0.1..2 s: inlet p "
              << 100 * worst_p << " %, axis u_z " << 100 * worst_u << " %; inlet p at 2 s "
              << last_inlet_pressure
              << " Pa (the flow still develops; Shah's developing-flow value at steady state is "
                 "about 9.8 Pa); |mass imbalance| per step at the production tolerances <= "
              << worst_mass;
    // Issue tolerance: within 3 % of pisoFoam at the same times.
    EXPECT_LE(worst_p, 0.03);
    EXPECT_LE(worst_u, 0.03);
}

TEST(FluidEntrance, MassBalanceWithTightPressure) {
    fluid::FluidSettings settings;
    settings.pressure_absolute_tolerance = 1e-15;
    settings.pressure_relative_tolerance = 1e-12;
    settings.pressure_final_relative_tolerance = 1e-12;
    fluidcase::FluidCase c(tube4k(), settings);
    c.solver->setVelocity(
        fields::VectorField(static_cast<std::size_t>(c.local->numLocal()), Vec3(0, 0, 0.137)));
    Real worst = 0, worst_cell = 0;
    for (int s = 0; s < 200; ++s) {
        const fluid::StepReport report = c.solver->step();
        worst = std::max(worst, std::abs(report.mass_imbalance));
        worst_cell = std::max(worst_cell, report.max_cell_mass_imbalance);
    }
    logInfo() << "entrance, pressure to 1e-12: |mass imbalance| ≤ " << worst << " (cell "
              << worst_cell << ") of the through-flow per step";
    // Issue tolerance: ≤ 1e-10 of the through-flow per step with the pressure solved tightly.
    EXPECT_LE(worst, 1e-10);
    EXPECT_LE(worst_cell, 1e-10);
}
