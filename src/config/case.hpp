#pragma once
// The case file (YAML, SI units) as typed, validated structs with every default filled in.
// The keys, their defaults, ranges, units and documentation are declared once, in the schema
// in case.cpp; validation, the resolved echo (resolvedYaml) and the key reference
// (schemaMarkdown, committed as cases/README.md) are all produced from that one table.
// Every problem in the input is an InputError with a one-line message that starts with the
// file name and, where known, the line.

#include "config/registry.hpp"
#include "core/types.hpp"

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tubebed::config {

// The structs start zeroed: the defaults are declared once, in the schema, and filled in by the
// parser (defaultMeshSpec() gives the schema's defaults for code that builds a spec itself).

// O-grid tube mesh: a square core block of core_cells × core_cells, surrounded by four blocks
// of core_cells × radial_cells reaching the wall, extruded in axial_layers along z.
struct MeshSpec {
    Real diameter = 0;
    Real length = 0;
    int core_cells = 0;
    int radial_cells = 0;
    int axial_layers = 0;
    Real radial_grading = 0; // size of the last (wall) radial cell over the first
    Real core_fraction = 0;  // half-width of the core square over the radius

    int cellsPerLayer() const { return core_cells * core_cells + 4 * core_cells * radial_cells; }
    long cellCount() const { return static_cast<long>(cellsPerLayer()) * axial_layers; }
    bool operator==(const MeshSpec&) const = default;
};

// Exactly one of the two is set: a mesh file to read, or a spec to build the mesh from.
struct MeshConfig {
    std::string file; // absolute path to an HDF5 mesh
    std::optional<MeshSpec> spec;
    bool operator==(const MeshConfig&) const = default;
};

struct FluidConfig {
    Real density = 0;
    Real viscosity = 0;      // dynamic, Pa·s
    Real inlet_velocity = 0; // superficial, m/s
    // Numerics of the fluid solver (names checked against the fluid module's tables).
    std::string inlet_profile;
    std::string convection;
    bool slip_wall = false;
    int correctors = 0;
    int non_orth_correctors = 0;
    Real pressure_tolerance = 0;
    Real pressure_relative_tolerance = 0;
    Real pressure_final_relative_tolerance = 0;
    int pressure_max_iterations = 0;
    int pressure_rebuild_interval = 0;
    std::string pressure_options;
    std::string pressure_preconditioner;
    std::string momentum_solver;
    Real momentum_tolerance = 0;
    int momentum_max_iterations = 0;
    bool operator==(const FluidConfig&) const = default;
};

struct Species {
    std::string name;
    Real diameter = 0;
    Real density = 0;
    Real youngs_modulus = 0;
    Real poisson_ratio = 0;
    Real restitution = 0;
    Real friction = 0;
    Real rolling_friction = 0;
    Real drag_coefficient = 0; // N·s/m, the stand-in drag of DEM-only scenes
    Real release_time = 0;     // s after insertion; held still until then
    int count = 0;
    Real insert_z_min = 0; // m; insert_z_min = insert_z_max = 0: stacked automatically
    Real insert_z_max = 0;
    bool operator==(const Species&) const = default;
};

// The material of one wall of the tube (its contacts with every species).
struct WallMaterial {
    Real youngs_modulus = 0;
    Real poisson_ratio = 0;
    Real restitution = 0;
    Real friction = 0;
    Real rolling_friction = 0;
    bool operator==(const WallMaterial&) const = default;
};

// Walls without a material of their own take, in each contact, the touching particle's.
struct WallsConfig {
    std::optional<WallMaterial> tube, bottom, top;
    bool operator==(const WallsConfig&) const = default;
};

struct TimeConfig {
    Real end = 0;
    Real fluid_dt = 0;
    Real dem_dt = 0;
    bool dem_dt_auto = false; // "auto": app::withDemStepResolved sets dem_dt before a run
    Real settle = 0;          // s, longest settling stage in still water before t = 0
    Real rest_velocity = 0;   // m/s, rms particle speed at which the settling stage ends
    bool operator==(const TimeConfig&) const = default;
};

// Which halves of the CFD-DEM a scene needs; a half that is off is not built.
struct PhysicsConfig {
    bool fluid = true;
    bool particles = true;
    bool operator==(const PhysicsConfig&) const = default;
};

struct DemConfig {
    std::string contact_model;
    std::string rolling_model;
    Real skin = 0;
    Real max_impact_speed = 0;
    Real time_step_fraction = 0;
    bool accept_long_time_step = false;
    Real stiffness_scale = 1; // on every Young's modulus of the contact law
    bool buoyancy_reduced_gravity = false;
    bool stand_in_drag = false;
    Real overlap_guard_fraction = 0;
    Real impact_guard_fraction = 0;
    int insertion_seed = 0;
    Real insertion_solid_fraction = 0;
    bool operator==(const DemConfig&) const = default;
};

// The CFD-DEM coupling (model names checked against the coupling module's registries).
struct CouplingConfig {
    bool two_way = true;
    bool accept_coarse_mesh = false; // two-way on fewer than 12 cells per cross-section
    std::string drag;
    bool newton_cap = false;
    std::string void_fraction;
    Real bandwidth = 0; // particle diameters
    Real void_fraction_floor = 0;
    std::string void_fraction_rate; // flux or difference
    Real big_particle_porosity = 0;
    Real big_particle_alpha_min = 0;
    bool pressure_gradient_force = true;
    bool viscous_force = true;
    bool virtual_mass = true;
    Real virtual_mass_coefficient = 0;
    std::string virtual_mass_form;
    std::string virtual_mass_treatment; // auto, implicit or explicit
    std::string drag_treatment;         // explicit or semi_implicit
    Real inlet_ramp_time = 0;           // s
    bool operator==(const CouplingConfig&) const = default;
};

struct ParallelConfig {
    Partitioner partitioner = Partitioner::slab;
    int halo_depth = 0;
    Real ghost_distance = 0;     // 0: the largest particle diameter
    std::string balance;         // cells or measured
    std::string dem_partition;   // fluid or particles
    Real rebalance_interval = 0; // s
    Real rebalance_threshold = 0;
    bool operator==(const ParallelConfig&) const = default;
};

struct OutputConfig {
    std::string directory; // empty: runs/<name> in the working directory
    Real particles_interval = 0;
    Real fields_interval = 0;
    Real monitor_interval = 0;
    Real contacts_interval = 0;   // 0: never; written with the particle snapshot that falls due
    Real checkpoint_interval = 0; // s; 0: only on SIGTERM/SIGUSR1
    bool operator==(const OutputConfig&) const = default;
};

struct Case {
    std::string name;
    std::string source_path; // the file it was read from (as given)
    MeshConfig mesh;
    FluidConfig fluid;
    Vec3 gravity = Vec3::Zero();
    std::vector<Species> species; // species 1 is species.front(), as numbered in the output
    WallsConfig walls;
    TimeConfig time;
    PhysicsConfig physics;
    DemConfig dem;
    CouplingConfig coupling;
    ParallelConfig parallel;
    OutputConfig output;

    Real largestParticleDiameter() const;
    Real latestReleaseTime() const; // the largest species[].release_time, s
    bool operator==(const Case& other) const;
};

// Reads and validates a case file. Relative paths in it are resolved against its folder.
// Each override is "KEY=VALUE" (tubebed --set): KEY a full key such as fluid.density or
// species[2].count, VALUE YAML; it replaces or adds that key before validation.
// `base: FILE` (or a list of files, merged in order) at the top level: the case is its base
// deep-merged with the file's own keys (maps merge key by key; a list of maps with as many
// entries as the base's merges entry by entry, e.g. species[2].count alone; any other value
// replaces the base's). Bases may have bases (up to 8 levels, no cycles); a base's `name` is
// not inherited and its relative mesh paths stay relative to the base's own folder.
Case loadCase(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from text (no `base:`); source_name names the file in messages and gives the folder for
// paths.
Case parseCase(const std::string& yaml_text, const std::string& source_name,
               const std::vector<std::string>& overrides = {});

// A standalone mesh spec file (the mesh.spec keys at the top level), same validation.
MeshSpec loadMeshSpec(const std::string& path);
MeshSpec parseMeshSpec(const std::string& yaml_text, const std::string& source_name);
// Every mesh spec key at its default (the reference 32 000-cell mesh).
MeshSpec defaultMeshSpec();

// Every key with its value, defaults filled in, units as comments; parseCase of it gives back
// the same Case (paths are absolute, so it can be read from any folder).
std::string resolvedYaml(const Case& case_config);

// The key reference as a Markdown document (committed as cases/README.md).
std::string schemaMarkdown();

std::string_view partitionerName(Partitioner partitioner);

} // namespace tubebed::config
