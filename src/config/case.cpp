// The case-file schema — every key declared once, here — and the functions that read a case,
// check what spans several keys, echo it resolved and render the key reference.

#include "config/case.hpp"

#include "config/schema.hpp"

#include <charconv>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

namespace tubebed::config {

using namespace schema;

// A reference to the member a key fills, for any constness of the target.
#define TUBEBED_MEMBER(member)                                                                     \
    [](auto& target) -> auto& {                                                                    \
        return target.member;                                                                      \
    }

const NameRegistry<Partitioner>& partitioners() {
    static const NameRegistry<Partitioner> registry(
        "partitioner",
        {{"slab", Partitioner::slab, "contiguous ranges of axial layers, one slab per rank"},
         {"metis", Partitioner::metis, "METIS k-way partition of the cell adjacency graph"}});
    return registry;
}

std::string_view partitionerName(Partitioner partitioner) {
    return partitioners().name(partitioner);
}

namespace {

// Mesh spec keys: the `mesh.spec` map, and the whole of a standalone spec file.
const Schema<MeshSpec>& meshSpecSchema() {
    static const Schema<MeshSpec> schema = [] {
        Schema<MeshSpec> s;
        s.real("diameter", TUBEBED_MEMBER(diameter), 0.0254, greaterThan(0), "m",
               "Inner diameter of the tube.");
        s.real("length", TUBEBED_MEMBER(length), 0.45, greaterThan(0), "m",
               "Length of the tube; the inlet is at z = 0, the outlet at z = length.");
        s.integer("core_cells", TUBEBED_MEMBER(core_cells), 8, closed(1, 512), "-",
                  "Cells along a side of the square core block.");
        s.integer("radial_cells", TUBEBED_MEMBER(radial_cells), 8, closed(1, 512), "-",
                  "Cells from the edge of the core block to the wall.");
        s.integer("axial_layers", TUBEBED_MEMBER(axial_layers), 100, closed(1, 100000), "-",
                  "Cell layers along the tube axis.");
        s.real("radial_grading", TUBEBED_MEMBER(radial_grading), 1.0, closed(0.01, 100), "-",
               "Size of the last (wall) radial cell over the first; < 1 refines at the wall.");
        s.real("core_fraction", TUBEBED_MEMBER(core_fraction), 0.4, closed(0.1, 0.7), "-",
               "Half-width of the core square as a fraction of the tube radius.");
        return s;
    }();
    return schema;
}

// The contact material keys a species and a wall share; `whose` names the owner in the
// descriptions ("the particle material", "this wall").
template <class Target>
void addMaterialKeys(Schema<Target>& s, const std::string& whose) {
    s.real("youngs_modulus", TUBEBED_MEMBER(youngs_modulus), required, greaterThan(0), "Pa",
           "Young's modulus of " + whose + ".");
    s.real("poisson_ratio", TUBEBED_MEMBER(poisson_ratio), required, openAbove(0, 0.5), "-",
           "Poisson ratio of " + whose + ".");
    s.real("restitution", TUBEBED_MEMBER(restitution), 0.5, openBelow(0, 1), "-",
           "Normal coefficient of restitution of " + whose +
               " (a contact of two materials takes the mean of the two).");
    s.real("friction", TUBEBED_MEMBER(friction), 0.5, atLeast(0), "-",
           "Coulomb friction coefficient of " + whose + " (a contact: the mean of the two).");
    s.real("rolling_friction", TUBEBED_MEMBER(rolling_friction), 0.0, atLeast(0), "-",
           "Rolling friction coefficient of " + whose +
               "; used only with dem.rolling_model: constant_torque.");
}

// Keys of a wall's material (`walls.tube`, `walls.bottom`, `walls.top`).
const Schema<WallMaterial>& wallMaterialSchema() {
    static const Schema<WallMaterial> schema = [] {
        Schema<WallMaterial> s;
        addMaterialKeys(s, "this wall");
        return s;
    }();
    return schema;
}

// Keys of each entry of `species`.
const Schema<Species>& speciesSchema() {
    static const Schema<Species> schema = [] {
        Schema<Species> s;
        s.text("name", TUBEBED_MEMBER(name), required,
               "Name of the species, unique in the case (e.g. alumina).");
        s.real("diameter", TUBEBED_MEMBER(diameter), required, greaterThan(0), "m",
               "Particle diameter; must be smaller than the tube diameter.");
        s.real("density", TUBEBED_MEMBER(density), required, greaterThan(0), "kg/m³",
               "Particle density.");
        addMaterialKeys(s, "the particle material");
        s.real("drag_coefficient", TUBEBED_MEMBER(drag_coefficient), 0.0, atLeast(0), "N·s/m",
               "Linear stand-in drag F = -c v of DEM-only scenes; used only with "
               "dem.stand_in_drag: true.");
        s.integer("count", TUBEBED_MEMBER(count), 0, atLeast(0), "-",
                  "Number of particles of this species to insert.");
        s.real("insert_z_min", TUBEBED_MEMBER(insert_z_min), 0.0, atLeast(0), "m",
               "Bottom of the insertion zone (sphere extent); insert_z_min = insert_z_max = 0: "
               "species are stacked from the bottom, the last species lowest.");
        s.real("insert_z_max", TUBEBED_MEMBER(insert_z_max), 0.0, atLeast(0), "m",
               "Top of the insertion zone; see insert_z_min.");
        s.real("release_time", TUBEBED_MEMBER(release_time), 0.0, atLeast(0), "s",
               "The species' particles are held still where they were inserted until this time "
               "after the insertion, so that the layer below lands before this one falls (the "
               "experiment's sequential pour). Coupled runs end the settling stage no earlier "
               "than 0.1 s after the last release.");
        return s;
    }();
    return schema;
}

std::filesystem::path resolveAgainst(const std::filesystem::path& folder,
                                     const std::string& given) {
    std::filesystem::path path(given);
    if (path.is_relative())
        path = folder / path;
    return std::filesystem::absolute(path).lexically_normal();
}

std::string readFile(const std::string& path, std::string_view what) {
    std::error_code error;
    if (std::filesystem::is_directory(path, error))
        throw InputError(path + ": is a folder, not " + std::string(what));
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(path + ": cannot open " + std::string(what) + " (" +
                         std::error_code(errno, std::generic_category()).message() + ")");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

Document documentFor(const std::string& source_name) {
    std::filesystem::path folder = std::filesystem::path(source_name).parent_path();
    return {source_name, folder.empty() ? std::filesystem::path(".") : folder};
}

// The `name` key: its default is the case file's stem.
Key<Case> nameKey() {
    Key<Case> key;
    key.path = "name";
    key.type = "string";
    key.default_text = "the case file's name without extension";
    key.allowed = "non-empty, no '/'";
    key.description = "Name of the case; the default output folder is named after it.";
    key.apply_default = [](Case& c, const ParseContext&) {
        c.name = std::filesystem::path(c.source_path).stem().string();
        if (c.name.empty())
            c.name = "case";
    };
    key.read = [](Case& c, const YAML::Node& node, int line, const ParseContext& context) {
        c.name = readString({node, "name", line, *context.document});
        if (c.name.empty() || c.name.find('/') != std::string::npos)
            fail(*context.document, line,
                 "name = '" + c.name + "' must be non-empty and contain no '/'");
    };
    key.write = [](const Case& c, int) -> std::optional<std::string> {
        return formatString(c.name);
    };
    return key;
}

Key<Case> meshFileKey() {
    Key<Case> key;
    key.path = "mesh.file";
    key.type = "path";
    key.default_text = "—";
    key.allowed = "an existing file";
    key.description = "HDF5 mesh file (from tubebed-mesh), relative to the case file's folder. "
                      "Give exactly one of mesh.file and mesh.spec.";
    key.read = [](Case& c, const YAML::Node& node, int line, const ParseContext& context) {
        const std::string given = readString({node, "mesh.file", line, *context.document});
        const std::filesystem::path path = resolveAgainst(context.document->folder, given);
        std::error_code error;
        if (!std::filesystem::is_regular_file(path, error))
            fail(*context.document, line,
                 "mesh.file = '" + given + "': no such file (looked for " + path.string() + ")");
        c.mesh.file = path.string();
    };
    key.write = [](const Case& c, int) -> std::optional<std::string> {
        if (c.mesh.file.empty())
            return std::nullopt;
        return formatString(c.mesh.file);
    };
    return key;
}

Key<Case> meshSpecKey() {
    Key<Case> key;
    key.path = "mesh.spec";
    key.type = "path or map";
    key.default_text = "—";
    key.allowed = "a mesh spec file, or a map of the mesh spec keys below";
    key.description = "The O-grid mesh to build: a spec file (relative to the case file's "
                      "folder, e.g. ../mesh/tube-32k.yaml) or the spec keys inline.";
    key.read = [](Case& c, const YAML::Node& node, int line, const ParseContext& context) {
        if (node.IsScalar()) {
            const std::string given = node.Scalar();
            const std::filesystem::path path = resolveAgainst(context.document->folder, given);
            std::error_code error;
            if (!std::filesystem::is_regular_file(path, error))
                fail(*context.document, line,
                     "mesh.spec = '" + given + "': no such file (looked for " + path.string() +
                         ")");
            c.mesh.spec = loadMeshSpec(path.string());
        } else if (node.IsMap()) {
            MeshSpec spec;
            ParseContext inner = context;
            inner.prefix = "mesh.spec.";
            meshSpecSchema().read(spec, node, line, inner);
            c.mesh.spec = spec;
        } else {
            fail(*context.document, line,
                 "mesh.spec must be a spec file path or a map of spec keys, not " +
                     describeNode(node));
        }
    };
    key.write = [](const Case& c, int child_indent) -> std::optional<std::string> {
        if (!c.mesh.spec)
            return std::nullopt;
        return "\n" + meshSpecSchema().write(*c.mesh.spec, child_indent);
    };
    return key;
}

// `time.dem_dt`: a step in seconds, or `auto` for the longest one the start-up check allows in
// whole sub-steps of the fluid step (resolved by the app, which knows the contact law).
Key<Case> demStepKey() {
    Key<Case> key;
    key.path = "time.dem_dt";
    key.type = "real or auto";
    key.default_text = formatReal(1.0e-6);
    key.allowed = "> 0, or auto";
    key.unit = "s";
    key.description = "DEM time step; at most time.fluid_dt, which in a coupled run must be a "
                      "whole multiple of it. auto: the longest step that divides "
                      "time.fluid_dt into whole sub-steps and passes the start-up check "
                      "(dem.time_step_fraction of the shortest Hertz time); a run's case.yaml "
                      "and `tubebed check` show the step chosen.";
    key.apply_default = [](Case& c, const ParseContext&) {
        c.time.dem_dt = 1.0e-6;
        c.time.dem_dt_auto = false;
    };
    key.read = [](Case& c, const YAML::Node& node, int line, const ParseContext& context) {
        c.time.dem_dt_auto = node.IsScalar() && node.Scalar() == "auto";
        if (c.time.dem_dt_auto) {
            c.time.dem_dt = 0.0;
            return;
        }
        if (node.IsScalar()) {
            const std::string& text = node.Scalar();
            char* end = nullptr;
            std::strtod(text.c_str(), &end);
            if (text.empty() || end != text.c_str() + text.size())
                fail(*context.document, line,
                     "time.dem_dt = " + text + " must be a step in seconds (> 0) or auto");
        }
        c.time.dem_dt =
            readReal({node, "time.dem_dt", line, *context.document}, greaterThan(0), "s");
    };
    key.write = [](const Case& c, int) -> std::optional<std::string> {
        return c.time.dem_dt_auto ? std::string("auto") : formatReal(c.time.dem_dt);
    };
    return key;
}

Key<Case> speciesKey() {
    Key<Case> key;
    key.path = "species";
    key.type = "list of maps";
    key.required = true;
    key.allowed = "at least one entry";
    key.description = "The particle species, numbered from 1 in this order (as in the output "
                      "files and in messages: species[1] is the first); keys below.";
    key.read = [](Case& c, const YAML::Node& node, int line, const ParseContext& context) {
        if (!node.IsSequence() || node.size() == 0)
            fail(*context.document, line,
                 "species must be a non-empty list of species (- name: ...), not " +
                     (node.IsSequence() ? std::string("an empty list") : describeNode(node)));
        c.species.clear();
        for (std::size_t i = 0; i < node.size(); ++i) {
            const YAML::Node entry = node[i];
            const int entry_line = lineOf(entry, line);
            const std::string label = "species[" + std::to_string(i + 1) + "]";
            if (!entry.IsMap())
                fail(*context.document, entry_line,
                     label + " must be a map of species keys, not " + describeNode(entry));
            Species species;
            ParseContext inner = context;
            inner.prefix = label + ".";
            speciesSchema().read(species, entry, entry_line, inner);
            c.species.push_back(species);
        }
    };
    key.write = [](const Case& c, int child_indent) -> std::optional<std::string> {
        std::string out = "\n";
        const std::size_t item_indent = static_cast<std::size_t>(child_indent);
        for (const Species& species : c.species) {
            std::string lines = speciesSchema().write(species, child_indent + 2);
            // "    name: ..." → "  - name: ..." for the first line of each entry
            lines.replace(item_indent, 2, "- ");
            out += lines;
        }
        return out;
    };
    return key;
}

// `walls.tube`, `walls.bottom`, `walls.top`: an optional map of wall material keys.
Key<Case> wallKey(const std::string& wall, std::optional<WallMaterial> WallsConfig::*member) {
    Key<Case> key;
    key.path = "walls." + wall;
    key.type = "map";
    key.default_text = "the particle's own material";
    key.allowed = "a map of the wall material keys below";
    key.description = "Material of the " + wall +
                      " wall; unset, each contact takes the touching particle's material.";
    key.read = [wall, member](Case& c, const YAML::Node& node, int line,
                              const ParseContext& context) {
        if (!node.IsMap())
            fail(*context.document, line,
                 "walls." + wall +
                     " must be a map of material keys (youngs_modulus, "
                     "poisson_ratio, restitution, friction), not " +
                     describeNode(node));
        WallMaterial material;
        ParseContext inner = context;
        inner.prefix = "walls." + wall + ".";
        wallMaterialSchema().read(material, node, line, inner);
        c.walls.*member = material;
    };
    key.write = [member](const Case& c, int child_indent) -> std::optional<std::string> {
        if (!(c.walls.*member))
            return std::nullopt;
        return "\n" + wallMaterialSchema().write(*(c.walls.*member), child_indent);
    };
    return key;
}

const Schema<Case>& caseSchema() {
    static const Schema<Case> schema = [] {
        Schema<Case> s;
        s.add(nameKey());
        s.add(meshFileKey());
        s.add(meshSpecKey());
        s.real("fluid.density", TUBEBED_MEMBER(fluid.density), 1000.0, greaterThan(0), "kg/m³",
               "Density of the liquid.");
        s.real("fluid.viscosity", TUBEBED_MEMBER(fluid.viscosity), 1.0e-3, greaterThan(0), "Pa·s",
               "Dynamic viscosity of the liquid.");
        s.real("fluid.inlet_velocity", TUBEBED_MEMBER(fluid.inlet_velocity), 0.137, closed(0, 10),
               "m/s", "Superficial velocity at the inlet (volume flux over the tube section).");
        s.text("fluid.inlet_profile", TUBEBED_MEMBER(fluid.inlet_profile), "uniform",
               "Inlet profile of the superficial velocity: uniform or parabolic (mean kept).");
        s.text("fluid.convection", TUBEBED_MEMBER(fluid.convection), "limited_linear",
               "Convection scheme: upwind, linear, linear_upwind or limited_linear.");
        s.boolean("fluid.slip_wall", TUBEBED_MEMBER(fluid.slip_wall), false,
                  "Slip tube wall (zero shear); false: no-slip.");
        s.integer("fluid.correctors", TUBEBED_MEMBER(fluid.correctors), 2, closed(1, 20), "-",
                  "PISO pressure correctors per fluid step.");
        s.integer("fluid.non_orth_correctors", TUBEBED_MEMBER(fluid.non_orth_correctors), 0,
                  closed(0, 20), "-", "Extra pressure solves per corrector (non-orthogonality).");
        s.real("fluid.pressure_tolerance", TUBEBED_MEMBER(fluid.pressure_tolerance), 1.0e-6,
               greaterThan(0), "-",
               "Absolute tolerance of the pressure solves: OpenFOAM's normalised residual, |b − "
               "Ax|₁ / (|Ax₀ − Ax̄₀|₁ + |b − Ax̄₀|₁), x₀ the initial guess.");
        s.real("fluid.pressure_relative_tolerance",
               TUBEBED_MEMBER(fluid.pressure_relative_tolerance), 0.01, openAbove(0, 1), "-",
               "Relative tolerance of the pressure solves except the final one.");
        s.real("fluid.pressure_final_relative_tolerance",
               TUBEBED_MEMBER(fluid.pressure_final_relative_tolerance), 0.0, openAbove(0, 1), "-",
               "Relative tolerance of the final pressure solve of a step.");
        s.integer("fluid.pressure_max_iterations", TUBEBED_MEMBER(fluid.pressure_max_iterations),
                  1000, closed(1, 100000), "-", "Iteration limit of a pressure solve.");
        s.integer("fluid.pressure_rebuild_interval",
                  TUBEBED_MEMBER(fluid.pressure_rebuild_interval), 100, closed(0, 1000000), "steps",
                  "Fluid steps between rebuilds of the pressure preconditioner; 0: never after the "
                  "first.");
        s.text("fluid.pressure_options", TUBEBED_MEMBER(fluid.pressure_options), "",
               "PETSc options of the pressure solver, e.g. \"-pressure_pc_type hypre\".");
        s.text("fluid.pressure_preconditioner", TUBEBED_MEMBER(fluid.pressure_preconditioner),
               "auto",
               "Preconditioner of the pressure solve: extruded, the exact inverse of the "
               "pressure Laplacian with its coefficients averaged per layer (extruded meshes on "
               "axial slabs: the tubes with partitioner slab); petsc, PETSc's from "
               "fluid.pressure_options (default GAMG); auto, extruded where it applies, else "
               "petsc. A -pressure_pc_type option overrides it.");
        s.text("fluid.momentum_solver", TUBEBED_MEMBER(fluid.momentum_solver), "gauss_seidel",
               "Momentum solver: gauss_seidel or petsc.");
        s.real("fluid.momentum_tolerance", TUBEBED_MEMBER(fluid.momentum_tolerance), 1.0e-5,
               greaterThan(0), "-",
               "Absolute tolerance of the momentum solves (the normalised residual of "
               "fluid.pressure_tolerance, per component).");
        s.integer("fluid.momentum_max_iterations", TUBEBED_MEMBER(fluid.momentum_max_iterations),
                  100, closed(1, 100000), "-", "Sweep or iteration limit of a momentum solve.");
        s.vector3("gravity", TUBEBED_MEMBER(gravity), Vec3(0.0, 0.0, -9.81), "m/s²",
                  "Gravitational acceleration; the tube axis is z, the inlet at the bottom.");
        s.add(speciesKey());
        s.add(wallKey("tube", &WallsConfig::tube));
        s.add(wallKey("bottom", &WallsConfig::bottom));
        s.add(wallKey("top", &WallsConfig::top));
        s.real("time.end", TUBEBED_MEMBER(time.end), required, greaterThan(0), "s",
               "Simulated time at which the run stops.");
        s.real("time.fluid_dt", TUBEBED_MEMBER(time.fluid_dt), 5.0e-4, greaterThan(0), "s",
               "Fluid time step.");
        s.add(demStepKey());
        s.real("time.settle", TUBEBED_MEMBER(time.settle), 0.0, atLeast(0), "s",
               "Coupled runs: longest settling stage in still water before the inflow starts "
               "at t = 0 (the paper's protocol); it ends early once the bed is at rest. 0: no "
               "settling stage.");
        s.real("time.rest_velocity", TUBEBED_MEMBER(time.rest_velocity), 0.005, greaterThan(0),
               "m/s",
               "The settling stage ends when the rms particle speed falls below this (checked "
               "every output.monitor_interval from 0.1 s after the last species' release).");
        s.boolean("physics.fluid", TUBEBED_MEMBER(physics.fluid), true,
                  "Solve the fluid; false: a DEM-only scene (the fluid half is not built).");
        s.boolean("physics.particles", TUBEBED_MEMBER(physics.particles), true,
                  "Move particles; false: a fluid-only scene (the DEM half is not built).");
        s.text("dem.contact_model", TUBEBED_MEMBER(dem.contact_model), "hertz_mindlin",
               "Contact law (registry of src/dem): hertz_mindlin.");
        s.text("dem.rolling_model", TUBEBED_MEMBER(dem.rolling_model), "none",
               "Rolling resistance: none or constant_torque.");
        s.real("dem.skin", TUBEBED_MEMBER(dem.skin), 5.0e-4, greaterThan(0), "m",
               "Verlet skin: neighbour lists are rebuilt when a particle has moved half of it.");
        s.real("dem.max_impact_speed", TUBEBED_MEMBER(dem.max_impact_speed), 1.0, greaterThan(0),
               "m/s",
               "Largest impact speed expected; sets the Hertz contact time of the step check.");
        s.real("dem.time_step_fraction", TUBEBED_MEMBER(dem.time_step_fraction), 0.1,
               openBelow(0, 1), "-",
               "Largest DEM step as a fraction of the shortest Hertz contact time. Measured for "
               "the paper's pairs: 0.02 keeps the restitution within 1 % of the damping law's; "
               "0.1 within 5 % (4.8 % at 1 m/s, 3.0 % at 0.2 m/s, 2.4 % at 0.05 m/s: "
               "tests/unit/dem/test_restitution.cpp); contact time and peak force within 1 % "
               "at both.");
        s.boolean("dem.accept_long_time_step", TUBEBED_MEMBER(dem.accept_long_time_step), false,
                  "Run even when time.dem_dt exceeds the step check's limit (stability studies).");
        s.real("dem.stiffness_scale", TUBEBED_MEMBER(dem.stiffness_scale), 1.0, openBelow(0, 1),
               "-",
               "Factor on every Young's modulus of the contact law (species and walls; the "
               "materials keep their given values). Softer contacts allow a longer DEM step: the "
               "Hertz time grows as the factor^(-2/5). For quick studies and presets "
               "(cases/presets).");
        s.boolean("dem.buoyancy_reduced_gravity", TUBEBED_MEMBER(dem.buoyancy_reduced_gravity),
                  false,
                  "DEM-only scenes: gravity reduced by buoyancy, g (1 - fluid.density/rho_p).");
        s.boolean("dem.stand_in_drag", TUBEBED_MEMBER(dem.stand_in_drag), false,
                  "DEM-only scenes: a linear drag -species.drag_coefficient v stands in for the "
                  "liquid.");
        s.real("dem.overlap_guard_fraction", TUBEBED_MEMBER(dem.overlap_guard_fraction), 0.1,
               openBelow(0, 1), "-",
               "An overlap beyond this fraction of the smaller radius stops the run.");
        s.real("dem.impact_guard_fraction", TUBEBED_MEMBER(dem.impact_guard_fraction), 0.33,
               openBelow(0, 1), "-",
               "A contact whose Hertz time at its own impact speed is shorter than "
               "time.dem_dt / this stops the run (fewer than 3 steps per collision gain or lose "
               "energy at random); it holds even with dem.accept_long_time_step.");
        s.integer("dem.insertion_seed", TUBEBED_MEMBER(dem.insertion_seed), 1, atLeast(0), "-",
                  "Seed of the random insertion (the same seed gives the same bed).");
        s.real("dem.insertion_solid_fraction", TUBEBED_MEMBER(dem.insertion_solid_fraction), 0.3,
               openBelow(0, 0.5), "-",
               "Solid fraction of the loose columns that automatic insertion zones are sized for.");
        s.boolean("coupling.two_way", TUBEBED_MEMBER(coupling.two_way), true,
                  "Two-way coupling; false: one-way (the fluid sees neither the particles' volume "
                  "nor their forces).");
        s.boolean("coupling.accept_coarse_mesh", TUBEBED_MEMBER(coupling.accept_coarse_mesh), false,
                  "Run two-way on fewer than 12 cells per cross-section (stability studies): "
                  "with 5, every void fraction model put a fluidized bed's pressure drop at "
                  "1.4-7.6 times its weight, so such a run is refused unless this is set.");
        s.text("coupling.drag", TUBEBED_MEMBER(coupling.drag), "gidaspow",
               "Drag law: gidaspow (Ergun / Wen-Yu, as the paper) or di_felice.");
        s.boolean("coupling.newton_cap", TUBEBED_MEMBER(coupling.newton_cap), false,
                  "Gidaspow: cap C_d at 0.44 for Re >= 1000 (textbook Wen-Yu); false: uncapped "
                  "(as CFDEM and the paper).");
        s.text("coupling.void_fraction", TUBEBED_MEMBER(coupling.void_fraction), "diffusion",
               "Void fraction model: diffusion, big_particle (cells no larger than its "
               "enlarged spheres) or centroid (two-way: cells of at least 2 diameters of the "
               "largest particle); both are refused at start-up outside those ranges.");
        s.real("coupling.bandwidth", TUBEBED_MEMBER(coupling.bandwidth), 1.0, greaterThan(0),
               "diameters",
               "Bandwidth b of the diffusion void fraction, in diameters of the largest species "
               "(a Gaussian of standard deviation b/sqrt(2)). In tubes of 4-5 bead diameters "
               "2 lets packed plugs look fluidized to the drag and the beds rise as plugs; 1 "
               "fluidizes them (jobs/expansion-study).");
        s.text("coupling.void_fraction_rate", TUBEBED_MEMBER(coupling.void_fraction_rate), "flux",
               "The d(eps)/dt of continuity: flux, the divergence of the particles' volume flux "
               "(deposited with the void fraction's weights), filtered as eps is: smooth in "
               "time, and over a bead's travel the change of eps to 2-5 % cell by cell "
               "(test_coupling_voidfraction_rate); difference, (eps - eps_old)/dt of the "
               "deposited eps, whose jumps as particle volume crosses cell faces make pressure "
               "spikes.");
        s.real("coupling.void_fraction_floor", TUBEBED_MEMBER(coupling.void_fraction_floor), 0.1,
               openBelow(0, 1), "-", "Void fraction below which a cell is reported.");
        s.real("coupling.big_particle_porosity", TUBEBED_MEMBER(coupling.big_particle_porosity),
               5.0, atLeast(1), "-",
               "big_particle: the particle volume is spread within R (porosity)^(1/3).");
        s.real("coupling.big_particle_alpha_min", TUBEBED_MEMBER(coupling.big_particle_alpha_min),
               0.1, openBelow(0, 1), "-",
               "big_particle: lower clip of the void fraction. With virtual mass, cells held "
               "below C_vm/(1 + C_vm) (1/3 at C_vm = 0.5) can oscillate: the preview beds "
               "did while settling at 0.1, 0.15 and 0.25 and settled at 0.35 (the run warns).");
        s.boolean("coupling.pressure_gradient_force",
                  TUBEBED_MEMBER(coupling.pressure_gradient_force), true,
                  "Pressure-gradient force -V_p grad p on the particles (with buoyancy).");
        s.boolean("coupling.viscous_force", TUBEBED_MEMBER(coupling.viscous_force), true,
                  "Viscous-stress force V_p div(tau) on the particles.");
        s.boolean("coupling.virtual_mass", TUBEBED_MEMBER(coupling.virtual_mass), true,
                  "Virtual mass force C_vm rho_f V_p (Du_f/Dt - dv_p/dt).");
        s.real("coupling.virtual_mass_coefficient",
               TUBEBED_MEMBER(coupling.virtual_mass_coefficient), 0.5, atLeast(0), "-",
               "C_vm of the virtual mass force.");
        s.text("coupling.virtual_mass_form", TUBEBED_MEMBER(coupling.virtual_mass_form), "code",
               "code: C_vm without an eps factor, added mass implicit in the DEM (as CFDEM); "
               "paper: C_vm (1 - eps), added mass from the previous step's acceleration.");
        s.text("coupling.virtual_mass_treatment", TUBEBED_MEMBER(coupling.virtual_mass_treatment),
               "auto",
               "auto, implicit or explicit: how the added mass -C rho_f V_p dv/dt enters. "
               "implicit: in the DEM integrator's mass (form code only); explicit: from the "
               "previous fluid step's dv/dt, unstable when the added mass reaches the particle "
               "mass (the run stops). auto: implicit for form code, explicit for form paper.");
        s.text("coupling.drag_treatment", TUBEBED_MEMBER(coupling.drag_treatment), "explicit",
               "explicit: the drag beta (u_f - v_p) at the start of the fluid step is held over "
               "its DEM sub-steps (as CFDEM); it needs beta dt_f / m < 1 (stable for every drag "
               "law up to quadratic in the slip), else the run stops. semi_implicit: beta and u_f "
               "are held and -beta v_p is taken implicitly at "
               "every sub-step (stable for any response time).");
        s.real("coupling.inlet_ramp_time", TUBEBED_MEMBER(coupling.inlet_ramp_time), 0.0,
               atLeast(0), "s",
               "Linear ramp of the inflow from 0 at t = 0 to fluid.inlet_velocity at this time; 0: "
               "the full inflow from the first step.");
        s.choice("parallel.partitioner", TUBEBED_MEMBER(parallel.partitioner), Partitioner::slab,
                 partitioners(), "How the cells are divided among ranks.");
        s.integer("parallel.halo_depth", TUBEBED_MEMBER(parallel.halo_depth), 1, closed(1, 4),
                  "cells", "Layers of halo cells copied from neighbouring ranks.");
        s.real("parallel.ghost_distance", TUBEBED_MEMBER(parallel.ghost_distance), 0.0, atLeast(0),
               "m",
               "Reach of ghost particles beyond a rank's cells in `tubebed selftest`; 0: the "
               "largest particle diameter. Runs ghost as far as the contacts reach (the "
               "largest particle diameter plus dem.skin).");
        s.text("parallel.balance", TUBEBED_MEMBER(parallel.balance), "cells",
               "Slab cuts (partitioner slab, coupled runs): cells, equal numbers of cells "
               "(deterministic); measured, equal measured cost (fluid cells and particles, timed "
               "by the run itself), moved when the bed changes. Results then depend on the "
               "partition at the solver tolerance, not bitwise reproducible.");
        s.text("parallel.dem_partition", TUBEBED_MEMBER(parallel.dem_partition), "fluid",
               "Where the DEM sub-steps of a coupled run on several ranks run: fluid, on the "
               "fluid's cells (each particle on the rank of the cell holding its centre); "
               "particles, on slabs of their own cut by particle count each fluid step, so that "
               "a bed inside one fluid slab shares its DEM among the ranks (the particles "
               "return for the coupling). Needs parallel.balance = cells.");
        s.real("parallel.rebalance_interval", TUBEBED_MEMBER(parallel.rebalance_interval), 0.25,
               greaterThan(0), "s",
               "balance measured: simulated time between checks of the measured balance (the "
               "first check comes after 20 fluid steps).");
        s.real("parallel.rebalance_threshold", TUBEBED_MEMBER(parallel.rebalance_threshold), 1.1,
               greaterThan(1), "-",
               "balance measured: the cuts move when the busiest rank's predicted cost exceeds "
               "the mean by this factor and new cuts would cut it by 5 % or more.");
        s.text("output.directory", TUBEBED_MEMBER(output.directory), "",
               "Run folder; empty: runs/<name> in the working directory.");
        s.real("output.particles_interval", TUBEBED_MEMBER(output.particles_interval), 0.01,
               greaterThan(0), "s", "Simulated time between particle snapshots.");
        s.real("output.fields_interval", TUBEBED_MEMBER(output.fields_interval), 0.1,
               greaterThan(0), "s", "Simulated time between fluid field snapshots.");
        s.real("output.monitor_interval", TUBEBED_MEMBER(output.monitor_interval), 0.001,
               greaterThan(0), "s", "Simulated time between rows of monitor.csv.");
        s.real("output.checkpoint_interval", TUBEBED_MEMBER(output.checkpoint_interval), 1.0,
               atLeast(0), "s",
               "Simulated time between checkpoints (checkpoint.h5, for `tubebed run CASE "
               "--restart RUN_DIR`), in every kind of run; 0: only when SIGTERM or SIGUSR1 "
               "arrives, which always writes one and stops the run cleanly.");
        s.real("output.contacts_interval", TUBEBED_MEMBER(output.contacts_interval), 0.1,
               atLeast(0), "s",
               "Simulated time between contact-network snapshots (the `contacts` dataset of "
               "particles.h5, written with the first particle snapshot due at or after each "
               "interval); 0: never. At least output.particles_interval unless 0.");
        return s;
    }();
    return schema;
}

#undef TUBEBED_MEMBER

int lineFor(const std::map<std::string, int>& key_lines, const std::string& key) {
    auto found = key_lines.find(key);
    return found == key_lines.end() ? 0 : found->second;
}

// Checks that span several keys, once each key is valid on its own.
void checkAcrossKeys(const Case& c, const Document& document,
                     const std::map<std::string, int>& key_lines) {
    if (c.mesh.file.empty() && !c.mesh.spec)
        fail(document, lineFor(key_lines, "mesh"),
             "missing required key 'mesh.file' or 'mesh.spec' (give exactly one)");
    if (!c.mesh.file.empty() && c.mesh.spec)
        fail(document, lineFor(key_lines, "mesh.spec"),
             "give only one of 'mesh.file' and 'mesh.spec', not both");

    for (std::size_t i = 0; i < c.species.size(); ++i) {
        const std::string label = "species[" + std::to_string(i + 1) + "]";
        const Species& species = c.species[i];
        if (species.name.empty())
            fail(document, lineFor(key_lines, label + ".name"), label + ".name is empty");
        for (std::size_t j = 0; j < i; ++j)
            if (c.species[j].name == species.name)
                fail(document, lineFor(key_lines, label + ".name"),
                     label + ".name = '" + species.name + "' is already the name of species[" +
                         std::to_string(j + 1) + "]");
        if (c.mesh.spec && species.diameter >= c.mesh.spec->diameter)
            fail(document, lineFor(key_lines, label + ".diameter"),
                 label + ".diameter = " + formatReal(species.diameter) +
                     " must be smaller than the tube diameter mesh.spec.diameter = " +
                     formatReal(c.mesh.spec->diameter) + " (m)");
    }

    if (c.output.contacts_interval > 0 && c.output.contacts_interval < c.output.particles_interval)
        fail(document, lineFor(key_lines, "output.contacts_interval"),
             "output.contacts_interval = " + formatReal(c.output.contacts_interval) +
                 " must be 0 (never) or at least output.particles_interval = " +
                 formatReal(c.output.particles_interval) +
                 " (s): contacts are stored with the particle snapshots");

    for (std::size_t i = 0; i < c.species.size(); ++i) {
        const Species& species = c.species[i];
        const bool automatic = species.insert_z_min == 0 && species.insert_z_max == 0;
        if (!automatic && species.insert_z_max - species.insert_z_min < species.diameter) {
            const std::string label = "species[" + std::to_string(i + 1) + "]";
            fail(document, lineFor(key_lines, label + ".insert_z_max"),
                 label + ".insert_z_max = " + formatReal(species.insert_z_max) +
                     " must exceed insert_z_min = " + formatReal(species.insert_z_min) +
                     " by at least the diameter " + formatReal(species.diameter) + " (m)");
        }
        if (c.time.settle > 0 && species.release_time >= c.time.settle) {
            const std::string label = "species[" + std::to_string(i + 1) + "]";
            fail(document, lineFor(key_lines, label + ".release_time"),
                 label + ".release_time = " + formatReal(species.release_time) +
                     " must be shorter than time.settle = " + formatReal(c.time.settle) +
                     " (s): the settling stage would end with the species still held");
        }
    }

    if (!c.time.dem_dt_auto && c.time.dem_dt > c.time.fluid_dt)
        fail(document, lineFor(key_lines, "time.dem_dt"),
             "time.dem_dt = " + formatReal(c.time.dem_dt) +
                 " must not exceed time.fluid_dt = " + formatReal(c.time.fluid_dt) +
                 " (s): the DEM takes several steps within each fluid step");
}

// Puts one "KEY=VALUE" into the tree, creating sections as needed; returns the key in the
// form the schema names it ("species[2].count"), so its messages can say it came from --set.
std::string applyOverride(YAML::Node& root, const std::string& assignment,
                          const Document& document) {
    const auto equals = assignment.find('=');
    if (equals == std::string::npos || equals == 0)
        fail(document, from_command_line,
             "'" + assignment + "' must be KEY=VALUE, e.g. parallel.partitioner=metis");
    const std::string key = assignment.substr(0, equals);
    YAML::Node value;
    try {
        value = YAML::Load(assignment.substr(equals + 1));
    } catch (const YAML::Exception& error) {
        fail(document, from_command_line,
             "'" + assignment + "': malformed YAML value: " + error.msg);
    }

    std::vector<std::string> parts;
    for (std::size_t start = 0;;) {
        const std::size_t dot = key.find('.', start);
        parts.push_back(key.substr(start, dot == std::string::npos ? dot : dot - start));
        if (dot == std::string::npos)
            break;
        start = dot + 1;
    }
    // yaml-cpp assigns through a Node, so the cursor moves with reset(), never with '='.
    YAML::Node cursor;
    cursor.reset(root);
    std::string canonical;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        std::string name = parts[i];
        std::optional<std::size_t> index;
        if (const auto bracket = name.find('['); bracket != std::string::npos) {
            const std::string digits =
                name.back() == ']' ? name.substr(bracket + 1, name.size() - bracket - 2) : "";
            std::size_t parsed = 0;
            auto [stop, error] =
                std::from_chars(digits.data(), digits.data() + digits.size(), parsed);
            if (digits.empty() || error != std::errc() || stop != digits.data() + digits.size() ||
                parsed == 0)
                fail(document, from_command_line,
                     "'" + assignment + "': '" + name + "' must be NAME[N] with N from 1");
            index = parsed;
            name = name.substr(0, bracket);
        }
        if (name.empty())
            fail(document, from_command_line, "'" + assignment + "': empty key name");
        if (!cursor.IsMap() && !cursor.IsNull())
            fail(document, from_command_line,
                 "'" + assignment + "': '" + canonical + "' is not a section");
        canonical += (canonical.empty() ? "" : ".") + name;
        const bool last = i + 1 == parts.size();
        if (!index) {
            if (last) {
                cursor[name] = value;
            } else {
                if (!cursor[name].IsDefined() || cursor[name].IsNull())
                    cursor[name] = YAML::Node(YAML::NodeType::Map); // a section the file lacks
                cursor.reset(cursor[name]);
            }
            continue;
        }
        YAML::Node list = cursor[name];
        if (!list.IsSequence() || list.size() < *index)
            fail(document, from_command_line,
                 "'" + assignment + "': the case has no " + name + "[" + std::to_string(*index) +
                     "]");
        canonical += "[" + std::to_string(*index) + "]";
        if (last)
            list[*index - 1] = value;
        else
            cursor.reset(list[*index - 1]);
    }
    return canonical;
}

} // namespace

Real Case::largestParticleDiameter() const {
    Real largest = 0.0;
    for (const Species& s : species)
        largest = std::max(largest, s.diameter);
    return largest;
}

Real Case::latestReleaseTime() const {
    Real latest = 0.0;
    for (const Species& s : species)
        latest = std::max(latest, s.release_time);
    return latest;
}

bool Case::operator==(const Case& other) const {
    return name == other.name && source_path == other.source_path && mesh == other.mesh &&
           fluid == other.fluid && gravity == other.gravity && species == other.species &&
           walls == other.walls && time == other.time && physics == other.physics &&
           dem == other.dem && coupling == other.coupling && parallel == other.parallel &&
           output == other.output;
}

namespace {
Case parseCaseTree(YAML::Node root, const Document& document, const std::string& source_name,
                   const std::vector<std::string>& overrides) {
    std::set<std::string> overridden;
    for (const std::string& assignment : overrides)
        overridden.insert(applyOverride(root, assignment, document));
    std::map<std::string, int> key_lines;
    Case result;
    result.source_path = source_name;
    caseSchema().read(result, root, 0, ParseContext{&document, "", &key_lines, &overridden});
    checkAcrossKeys(result, document, key_lines);
    return result;
}
} // namespace

Case parseCase(const std::string& yaml_text, const std::string& source_name,
               const std::vector<std::string>& overrides) {
    const Document document = documentFor(source_name);
    return parseCaseTree(parseTopLevelMap(yaml_text, document), document, source_name, overrides);
}

namespace {

// a deep-merged over by b (see case.hpp, `base:`).
YAML::Node mergeNodes(const YAML::Node& a, const YAML::Node& b) {
    if (a.IsMap() && b.IsMap()) {
        YAML::Node result = YAML::Clone(a);
        for (const auto& entry : b) {
            const std::string key = entry.first.as<std::string>();
            result[key] = result[key].IsDefined() ? mergeNodes(result[key], entry.second)
                                                  : YAML::Clone(entry.second);
        }
        return result;
    }
    if (a.IsSequence() && b.IsSequence() && a.size() == b.size()) {
        bool maps = true;
        for (std::size_t i = 0; i < a.size(); ++i)
            maps = maps && a[i].IsMap() && b[i].IsMap();
        if (maps) {
            YAML::Node result(YAML::NodeType::Sequence);
            for (std::size_t i = 0; i < a.size(); ++i)
                result.push_back(mergeNodes(a[i], b[i]));
            return result;
        }
    }
    return YAML::Clone(b);
}

// A base's own relative mesh paths, made absolute so that they keep pointing where the base
// meant once merged into a case elsewhere.
void anchorPaths(YAML::Node& root, const std::filesystem::path& folder) {
    YAML::Node mesh = root["mesh"];
    if (!mesh.IsMap())
        return;
    for (const char* key : {"file", "spec"})
        if (mesh[key].IsScalar())
            mesh[key] = resolveAgainst(folder, mesh[key].as<std::string>()).string();
}

constexpr int max_base_depth = 8;

// The file's tree with its bases merged under it; `chain` holds the files being read (cycles).
YAML::Node loadWithBases(const std::string& path, std::vector<std::string>& chain) {
    const Document document = documentFor(path);
    YAML::Node root = parseTopLevelMap(readFile(path, "a case file"), document);
    const YAML::Node base = root["base"];
    if (!base.IsDefined())
        return root;
    std::vector<std::string> names;
    if (base.IsScalar())
        names.push_back(base.as<std::string>());
    else if (base.IsSequence())
        for (const auto& item : base) {
            if (!item.IsScalar())
                fail(document, lineOf(item, 0), "base: each entry must be a case file path");
            names.push_back(item.as<std::string>());
        }
    else
        fail(document, lineOf(base, 0), "base must be a case file path or a list of them");
    YAML::Node merged(YAML::NodeType::Map);
    for (const std::string& name : names) {
        const std::string base_path = resolveAgainst(document.folder, name).string();
        std::error_code error;
        if (!std::filesystem::is_regular_file(base_path, error))
            fail(document, lineOf(base, 0),
                 "base = '" + name + "': no such case file (looked for " + base_path + ")");
        if (std::find(chain.begin(), chain.end(), base_path) != chain.end())
            fail(document, lineOf(base, 0),
                 "base = '" + name + "' includes itself (through " + chain.back() + ")");
        if (static_cast<int>(chain.size()) >= max_base_depth)
            fail(document, lineOf(base, 0),
                 "base: more than " + std::to_string(max_base_depth) + " levels of bases");
        chain.push_back(base_path);
        YAML::Node inherited = loadWithBases(base_path, chain);
        chain.pop_back();
        inherited.remove("name"); // a case is named by its own file
        anchorPaths(inherited, documentFor(base_path).folder);
        merged = mergeNodes(merged, inherited);
    }
    root.remove("base");
    return mergeNodes(merged, root);
}

} // namespace

Case loadCase(const std::string& path, const std::vector<std::string>& overrides) {
    const std::string text = readFile(path, "a case file");
    const Document document = documentFor(path);
    if (!parseTopLevelMap(text, document)["base"].IsDefined())
        return parseCase(text, path, overrides);
    std::vector<std::string> chain{resolveAgainst(".", path).string()};
    YAML::Node merged = loadWithBases(path, chain);
    Document merged_document = document;
    merged_document.name = path + " (or its base)";
    merged_document.merged = true;
    return parseCaseTree(merged, merged_document, path, overrides);
}

MeshSpec parseMeshSpec(const std::string& yaml_text, const std::string& source_name) {
    const Document document = documentFor(source_name);
    const YAML::Node root = parseTopLevelMap(yaml_text, document);
    MeshSpec spec;
    meshSpecSchema().read(spec, root, 0, ParseContext{&document, "", nullptr, nullptr});
    return spec;
}

MeshSpec defaultMeshSpec() {
    return parseMeshSpec("{}", "defaults");
}

MeshSpec loadMeshSpec(const std::string& path) {
    return parseMeshSpec(readFile(path, "a mesh spec file"), path);
}

std::string resolvedYaml(const Case& case_config) {
    return "# Resolved case: every key with its value, defaults filled in (SI units).\n"
           "# Read from " +
           case_config.source_path + "\n" + caseSchema().write(case_config, 0);
}

std::string schemaMarkdown() {
    std::string out =
        "<!-- Generated by `tubebed check --schema` from the schema in src/config/case.cpp; "
        "do not edit by hand. -->\n"
        "# Case file reference\n"
        "\n"
        "A case is one YAML file in SI units; `tubebed check case.yaml` validates it and "
        "`tubebed run` writes it back, resolved (every key with its value), into the run "
        "folder. `paper/` holds the paper's runs, `demo.yaml` a short layer inversion.\n"
        "\n"
        "- Every key not listed is an error (with a suggestion for near misses), and so are "
        "duplicate keys, values of the wrong type, numbers out of range, NaN and infinities.\n"
        "- Keys marked **required** must be given; every other key has the default shown.\n"
        "- Ranges: `[a, b]` includes both ends, `(a, b]` excludes a, `[a, b)` excludes b.\n"
        "- Integers are written without a decimal point.\n"
        "- Relative paths (`mesh.file`, `mesh.spec`) are resolved against the case file's "
        "folder.\n"
        "- `base: FILE` (or a list of files) at the top level starts the case from other case "
        "files, deep-merged in order, then the file's own keys over them: maps merge key by "
        "key, a list of maps with as many entries as the base's merges entry by entry (so "
        "`species: [{count: 50}, {count: 100}]` changes only the counts), any other value "
        "replaces the base's. A base's `name` is not inherited; its relative paths stay "
        "relative to its own folder. `cases/paper/` uses this for the paper's runs.\n"
        "\n"
        "## Case keys\n"
        "\n" +
        caseSchema().markdownTable("") +
        "\n"
        "## Mesh spec keys\n"
        "\n"
        "The keys of `mesh.spec` when given inline, and the whole content of a mesh spec file "
        "such as `mesh/tube-32k.yaml` (there without the `mesh.spec.` prefix). The cross-section "
        "has core_cells² + 4·core_cells·radial_cells cells.\n"
        "\n" +
        meshSpecSchema().markdownTable("mesh.spec.") +
        "\n"
        "## Species keys\n"
        "\n"
        "The keys of each entry of the `species` list.\n"
        "\n" +
        speciesSchema().markdownTable("species[].") +
        "\n"
        "## Wall material keys\n"
        "\n"
        "The keys of `walls.tube`, `walls.bottom` and `walls.top` (each optional: a wall without "
        "one takes, in each contact, the touching particle's material), e.g. "
        "`walls: {tube: {youngs_modulus: 63.0e+9, poisson_ratio: 0.2, friction: 0.2}}` for "
        "a glass tube.\n"
        "\n" +
        wallMaterialSchema().markdownTable("walls.*.") +
        "\n"
        "## Model names\n"
        "\n"
        "| key | name | meaning |\n"
        "|---|---|---|\n";
    for (const auto& entry : partitioners().entries())
        out += "| `parallel.partitioner` | `" + std::string(entry.name) + "` | " +
               markdownCell(entry.description) + " |\n";
    return out;
}

} // namespace tubebed::config
