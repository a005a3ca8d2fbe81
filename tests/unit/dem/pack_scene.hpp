#pragma once
// The paper's packing scene as the peer LIGGGHTS pour sets it up
// (jobs/bench/peers/liggghts_pour.in): species 2 (aluminum) inserted at random in a lower
// stretch at 33 % solid, species 1 (alumina) in a stretch 1 cm above it, both at t = 0, then
// settling under buoyancy-reduced gravity with the stand-in linear drag (γ1 = 5.97e-3 N·s/m,
// γ2 = 0.335 γ1), walls of alumina. Shared by the pack test and the pack/bench tool.

#include "dem/dem_system.hpp"
#include "dem_test_setup.hpp"
#include "particles/insertion.hpp"

#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace tubebed::testing {

struct BedCase {
    const char* name;
    int alumina;
    int aluminum;
    Real settle_time; // s, as in the peer runs
};

inline const BedCase& bedCase(const std::string& name) {
    static const BedCase cases[] = {
        {"I", 150, 150, 0.8}, {"II", 150, 250, 1.0}, {"III", 250, 150, 1.0}, {"IV", 250, 250, 1.1}};
    for (const auto& c : cases)
        if (name == c.name)
            return c;
    throw std::invalid_argument("unknown bed case " + name);
}

inline const dem::TubeWalls pack_walls{0.0127, 0.0, 0.45};

inline dem::DemSettings packSettings(const BedCase& c, std::uint64_t seed, Real youngs_scale,
                                     Real time_step, Real tube_radius = pack_walls.radius) {
    dem::DemSettings s = paperSettings(0.5, 0.5);
    for (auto& sp : s.species)
        sp.material.youngs_modulus *= youngs_scale;
    s.walls.tube = s.walls.bottom = s.walls.top = s.species[0].material;
    s.gravity = Vec3(0, 0, -9.81);
    s.buoyancy_reduced_gravity = true;
    s.stand_in_drag = true;
    s.time_step =
        time_step > 0 ? time_step : s.time_step_fraction * dem::timeStepReport(s).min_hertz_time;
    s.accept_long_time_step = time_step > 0; // an explicit step is the caller's choice
    const Real r = tube_radius;
    const Real h2 = particles::insertionHeight(c.aluminum, s.species[1].radius(), r, 0.33);
    const Real h1 = particles::insertionHeight(c.alumina, s.species[0].radius(), r, 0.33);
    s.insertion.seed = seed;
    s.insertion.batches = {{2, c.aluminum, 0.0, h2}, {1, c.alumina, h2 + 0.01, h2 + 0.01 + h1}};
    return s;
}

// LIGGGHTS `custom id type x y z radius vx vy vz` layout, readable by liggghts_heights.py.
// One particle of a dump: id (from 0), species, radius, centre and velocity.
struct DumpRow {
    long long id = 0;
    int species = 1;
    Real radius = 0;
    Vec3 position = Vec3::Zero();
    Vec3 velocity = Vec3::Zero();
};

// The box is the tube's with 0.8 mm to spare each side (readers take the tube's radius from it).
inline constexpr Real dump_box_margin = 0.0008;
inline void writeDump(const std::string& path, const std::vector<DumpRow>& rows, long step,
                      Real box_top = 0.45, Real tube_radius = pack_walls.radius) {
    FILE* f = std::fopen(path.c_str(), "w");
    if (!f)
        throw std::runtime_error("cannot write " + path);
    std::fprintf(f, "ITEM: TIMESTEP\n%ld\nITEM: NUMBER OF ATOMS\n%zu\n", step, rows.size());
    const Real half = tube_radius + dump_box_margin;
    std::fprintf(f, "ITEM: BOX BOUNDS ff ff ff\n%.17g %.17g\n%.17g %.17g\n0 %.17g\n", -half, half,
                 -half, half, box_top);
    std::fprintf(f, "ITEM: ATOMS id type x y z radius vx vy vz\n");
    for (const auto& r : rows)
        std::fprintf(f, "%lld %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", r.id + 1, r.species,
                     r.position.x(), r.position.y(), r.position.z(), r.radius, r.velocity.x(),
                     r.velocity.y(), r.velocity.z());
    std::fclose(f);
}

inline void writeDump(const std::string& path, const particles::ParticleStore& s, long step) {
    std::vector<DumpRow> rows;
    for (std::size_t i = 0; i < s.numOwned(); ++i)
        rows.push_back({static_cast<long long>(s.id[i]), s.species[i], s.radius[i], s.position[i],
                        s.velocity[i]});
    writeDump(path, rows, step);
}

} // namespace tubebed::testing
