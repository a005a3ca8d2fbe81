#pragma once
// Every setting of the DEM, in SI units, with its default. The case file fills these structs;
// tests build them directly. DemSettings::validate() checks ranges and names (InputError).
//
// | setting                          | unit   | default        | range                          |
// |----------------------------------|--------|----------------|--------------------------------|
// | species[].diameter               | m      | (required)     | > 0                            |
// | species[].density                | kg/m³  | (required)     | > 0                            |
// | species[].material.youngs_modulus| Pa     | (required)     | > 0                            |
// | species[].material.poisson_ratio | 1      | (required)     | (-1, 0.5)                      |
// | species[].material.restitution   | 1      | 0.5            | (0, 1]                         |
// | species[].material.friction      | 1      | 0.5            | ≥ 0                            |
// | species[].material.rolling_friction | 1   | 0              | ≥ 0 (used by rolling_model)    |
// | species[].added_mass_coefficient | 1      | 0              | ≥ 0 (m_eff = m + C ρ_f V)      |
// | species[].drag_coefficient       | N·s/m  | 0              | ≥ 0 (stand-in drag only)       |
// | species[].release_time           | s      | 0              | ≥ 0 (held still until then)    |
// | walls.{tube,bottom,top}          | —      | particle's own | a material, or unset           |
// | contact_model                    | name   | hertz_mindlin  | contact_registry.hpp           |
// | rolling_model                    | name   | none           | none, constant_torque          |
// | time_step                        | s      | 1e-6           | > 0                            |
// | skin                             | m      | 5e-4           | > 0                            |
// | max_impact_speed                 | m/s    | 1              | > 0                            |
// | time_step_fraction               | 1      | 0.02           | (0, 1]: dt ≤ fraction · T_H    |
// | accept_long_time_step            | bool   | false          | true lets dt exceed the limit  |
// | gravity                          | m/s²   | (0, 0, -9.81)  | any                            |
// | fluid_density                    | kg/m³  | 1000           | ≥ 0 (buoyancy, added mass)     |
// | buoyancy_reduced_gravity         | bool   | false          | g(1 − ρ_f/ρ_p) per species     |
// | stand_in_drag                    | bool   | false          | F = −drag_coefficient · v      |
// | overlap_guard_fraction           | 1      | 0.1            | (0, 1): δ/r beyond it stops    |
// | impact_guard_fraction            | 1      | 0.33           | (0, 1]: dt beyond it of the    |
// |                                  |        |                | T_H at a contact's own impact  |
// |                                  |        |                | speed stops                    |
// | insertion.seed                   | —      | 1              | any 64-bit integer             |
// | insertion.batches[]              | —      | none           | species, count, z_min, z_max   |
//
// time_step_fraction = 0.02: the fraction that holds the restitution within 1 % of the input
// for every pair at 0.05–1 m/s and any phase of contact entry (measured worst 0.87 %; at 0.1,
// LIGGGHTS's usual 10 % and the case files' default, the worst is 4.8 % at 1 m/s, 3.0 % at
// 0.2 m/s and 2.4 % at 0.05 m/s, while contact duration and peak force stay within 0.9 %:
// tests/unit/dem/test_restitution.cpp). The error comes from the δ^{1/4} damping, whose onset
// and end no fixed step resolves; it falls only as about Δt^{1.25}.
//
// Mixed pairs (two species, or a particle and a wall with its own material) take the
// arithmetic mean of the two restitution, friction and rolling-friction coefficients; the
// elastic constants combine as in docs/models.md 3.1.

#include "core/types.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tubebed::dem {

struct MaterialSettings {
    Real youngs_modulus = 0;
    Real poisson_ratio = 0;
    Real restitution = 0.5;
    Real friction = 0.5;
    Real rolling_friction = 0;
};

struct SpeciesSettings {
    std::string name;
    Real diameter = 0;
    Real density = 0;
    MaterialSettings material;
    Real added_mass_coefficient = 0;
    Real drag_coefficient = 0;
    Real release_time = 0; // s of DEM time: held still (zero inverse mass) until then

    Real radius() const { return diameter / 2; }
    Real volume() const { return constants::pi * diameter * diameter * diameter / 6; }
    Real mass() const { return density * volume(); }
    Real inertia() const { return 0.4 * mass() * radius() * radius(); } // solid sphere
};

// The three walls of the tube. Unset means: the touching particle's own material.
struct WallMaterials {
    std::optional<MaterialSettings> tube;
    std::optional<MaterialSettings> bottom;
    std::optional<MaterialSettings> top;
};

struct InsertionBatchSettings {
    int species = 1; // 1-based
    int count = 0;
    Real z_min = 0; // m, range of the spheres' extent
    Real z_max = 0;
};

struct InsertionSettings {
    std::uint64_t seed = 1;
    std::vector<InsertionBatchSettings> batches;
};

struct DemSettings {
    std::vector<SpeciesSettings> species; // species 1 is species[0]
    WallMaterials walls;
    std::string contact_model = "hertz_mindlin";
    std::string rolling_model = "none";
    Real time_step = 1e-6;
    Real skin = 5e-4;
    Real max_impact_speed = 1.0;
    Real time_step_fraction = 0.02;
    bool accept_long_time_step = false;
    Vec3 gravity = Vec3(0, 0, -9.81);
    Real fluid_density = 1000;
    bool buoyancy_reduced_gravity = false;
    bool stand_in_drag = false;
    Real overlap_guard_fraction = 0.1;
    // A contact must last longer than dt / impact_guard_fraction at its own impact speed: a
    // collision resolved in fewer steps gains or loses energy at random (measured by
    // tests/stability: e = 1.23 for e = 0.5 at dt = T_H/2, 62 % low at T_H/2.5, 6 % at T_H/3.3).
    // Unlike the start-up check it holds whatever the case accepts.
    Real impact_guard_fraction = 0.33;
    InsertionSettings insertion;

    // Throws InputError naming the first setting out of range.
    void validate() const;
    Real largestRadius() const;
};

// The tube the particles live in: a cylinder of radius `radius` around the z axis, closed by
// the planes z = bottom (inlet) and z = top (outlet).
struct TubeWalls {
    Real radius = 0.0127;
    Real bottom = 0;
    Real top = 0.45;
};

} // namespace tubebed::dem
