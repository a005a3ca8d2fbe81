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
    int count = 0;
    bool operator==(const Species&) const = default;
};

struct TimeConfig {
    Real end = 0;
    Real fluid_dt = 0;
    Real dem_dt = 0;
    bool operator==(const TimeConfig&) const = default;
};

struct ParallelConfig {
    Partitioner partitioner = Partitioner::slab;
    int halo_depth = 0;
    Real ghost_distance = 0; // 0: the largest particle diameter
    bool operator==(const ParallelConfig&) const = default;
};

struct OutputConfig {
    std::string directory; // empty: runs/<name> in the working directory
    Real particles_interval = 0;
    Real fields_interval = 0;
    Real monitor_interval = 0;
    bool operator==(const OutputConfig&) const = default;
};

struct Case {
    std::string name;
    std::string source_path; // the file it was read from (as given)
    MeshConfig mesh;
    FluidConfig fluid;
    Vec3 gravity = Vec3::Zero();
    std::vector<Species> species; // species 1 is species.front(), as numbered in the output
    TimeConfig time;
    ParallelConfig parallel;
    OutputConfig output;

    Real largestParticleDiameter() const;
    bool operator==(const Case& other) const;
};

// Reads and validates a case file. Relative paths in it are resolved against its folder.
// Each override is "KEY=VALUE" (tubebed --set): KEY a full key such as fluid.density or
// species[2].count, VALUE YAML; it replaces or adds that key before validation.
Case loadCase(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from text; source_name names the file in messages and gives the folder for paths.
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
