// Tests of the case file: every malformed file under bad/ is refused with its expected one-line
// message; good cases get their defaults, echo and re-read to the same Case; the committed
// demo, stock mesh specs and key reference agree with the code.

#include "config/case.hpp"
#include "core/error.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>

namespace tubebed::config {
namespace {

const std::filesystem::path source_dir = TUBEBED_SOURCE_DIR;
const std::filesystem::path bad_dir = source_dir / "tests/unit/config/bad";

std::string readText(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

void writeText(const std::filesystem::path& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

// The message a malformed file must produce: its "# expect: " first line, or this table for
// files that cannot carry one. A fragment starting with ':' must follow the file name
// directly, so it pins the line number too.
std::string expectedFragment(const std::filesystem::path& path) {
    if (path.filename() == "empty.yaml")
        return ": the file is empty (no keys)";
    const std::string text = readText(path);
    const std::string marker = "# expect: ";
    if (!text.starts_with(marker))
        return "";
    return text.substr(marker.size(), text.find('\n') - marker.size());
}

std::vector<std::filesystem::path> filesIn(const std::filesystem::path& folder) {
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(folder))
        if (entry.is_regular_file())
            files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

template <typename Load>
void expectRefused(const std::filesystem::path& path, Load load) {
    SCOPED_TRACE(path.filename().string());
    const std::string fragment = expectedFragment(path);
    ASSERT_FALSE(fragment.empty()) << "no '# expect: ' line and no entry in the table";
    try {
        load(path.string());
        ADD_FAILURE() << "accepted, expected: " << fragment;
    } catch (const InputError& error) {
        const std::string message = error.what();
        EXPECT_TRUE(message.starts_with(path.string())) << message;
        EXPECT_EQ(message.find('\n'), std::string::npos) << message;
        if (fragment.starts_with(':'))
            EXPECT_TRUE(message.starts_with(path.string() + fragment)) << message;
        else
            EXPECT_NE(message.find(fragment), std::string::npos) << message;
    }
}

TEST(CaseFile, EveryMalformedCaseIsRefusedWithItsMessage) {
    const auto files = filesIn(bad_dir);
    EXPECT_GE(files.size(), 20u);
    for (const auto& path : files)
        expectRefused(path, [](const std::string& p) { loadCase(p); });
}

TEST(CaseFile, EveryMalformedMeshSpecIsRefusedWithItsMessage) {
    const auto files = filesIn(bad_dir / "mesh_spec");
    EXPECT_GE(files.size(), 3u);
    for (const auto& path : files)
        expectRefused(path, [](const std::string& p) { loadMeshSpec(p); });
}

TEST(CaseFile, MissingFileAndFolderAreInputErrors) {
    EXPECT_THROW(loadCase((bad_dir / "no-such-case.yaml").string()), InputError);
    try {
        loadCase(bad_dir.string());
        ADD_FAILURE() << "a folder was accepted";
    } catch (const InputError& error) {
        EXPECT_NE(std::string(error.what()).find("is a folder"), std::string::npos);
    }
}

const char* const minimal_case = R"(
mesh:
  spec: {}
species:
  - name: glass
    diameter: 0.003
    density: 2500
    youngs_modulus: 6.0e+10
    poisson_ratio: 0.25
time:
  end: 0.5
)";

TEST(CaseFile, DefaultsAreFilledIn) {
    const Case c = parseCase(minimal_case, "some/folder/minimal.yaml");
    EXPECT_EQ(c.name, "minimal"); // the file's stem
    EXPECT_EQ(c.source_path, "some/folder/minimal.yaml");
    ASSERT_TRUE(c.mesh.spec.has_value());
    EXPECT_TRUE(c.mesh.file.empty());
    // Exact comparisons throughout: defaults are copied, never computed.
    EXPECT_EQ(c.mesh.spec->diameter, 0.0254);
    EXPECT_EQ(c.mesh.spec->length, 0.45);
    EXPECT_EQ(c.mesh.spec->core_cells, 8);
    EXPECT_EQ(c.mesh.spec->radial_cells, 8);
    EXPECT_EQ(c.mesh.spec->axial_layers, 100);
    EXPECT_EQ(c.mesh.spec->radial_grading, 1.0);
    EXPECT_EQ(c.mesh.spec->core_fraction, 0.4);
    EXPECT_EQ(c.fluid.density, 1000.0);
    EXPECT_EQ(c.fluid.viscosity, 1e-3);
    EXPECT_EQ(c.fluid.inlet_velocity, 0.137);
    EXPECT_EQ(c.gravity, Vec3(0.0, 0.0, -9.81));
    ASSERT_EQ(c.species.size(), 1u);
    EXPECT_EQ(c.species[0].name, "glass");
    EXPECT_EQ(c.species[0].youngs_modulus, 6e10);
    EXPECT_EQ(c.species[0].restitution, 0.5);
    EXPECT_EQ(c.species[0].friction, 0.5);
    EXPECT_EQ(c.species[0].count, 0);
    EXPECT_EQ(c.time.end, 0.5);
    EXPECT_EQ(c.time.fluid_dt, 5e-4);
    EXPECT_EQ(c.time.dem_dt, 1e-6);
    EXPECT_EQ(c.parallel.partitioner, Partitioner::slab);
    EXPECT_EQ(c.parallel.halo_depth, 1);
    EXPECT_EQ(c.parallel.ghost_distance, 0.0);
    EXPECT_EQ(c.output.directory, "");
    EXPECT_EQ(c.output.particles_interval, 0.01);
    EXPECT_EQ(c.output.fields_interval, 0.1);
    EXPECT_EQ(c.output.monitor_interval, 0.001);
    EXPECT_EQ(c.output.contacts_interval, 0.1);
    EXPECT_EQ(defaultMeshSpec(), *c.mesh.spec);
}

TEST(CaseFile, InlineSpecKeepsTheKeysGivenAndDefaultsTheRest) {
    std::string text = minimal_case;
    text.replace(text.find("spec: {}"), 8, "spec: {core_cells: 4, radial_grading: 0.5}");
    text += "parallel:\n  partitioner: metis\n  halo_depth: 2\n";
    const Case c = parseCase(text, "inline.yaml");
    // Exact: values are parsed from the text or copied from the schema, never computed.
    EXPECT_EQ(c.mesh.spec->core_cells, 4);
    EXPECT_EQ(c.mesh.spec->radial_grading, 0.5);
    EXPECT_EQ(c.mesh.spec->radial_cells, 8);
    EXPECT_EQ(c.parallel.partitioner, Partitioner::metis);
    EXPECT_EQ(c.parallel.halo_depth, 2);
    EXPECT_EQ(c.name, "inline");
}

TEST(CaseFile, EmptySectionTakesAllDefaults) {
    const Case c = parseCase(std::string(minimal_case) + "fluid:\noutput:\n", "x.yaml");
    EXPECT_EQ(c.fluid.density, 1000.0); // copied default, exact
    EXPECT_EQ(c.output.fields_interval, 0.1);
}

TEST(CaseFile, ResolvedYamlReadsBackToTheSameCase) {
    const Case original = parseCase(minimal_case, "minimal.yaml");
    const std::string resolved = resolvedYaml(original);
    const Case again = parseCase(resolved, "minimal.yaml");
    EXPECT_TRUE(again == original) << resolved;
    EXPECT_EQ(resolvedYaml(again), resolved);
    // Every key appears, defaults included.
    for (const char* key : {"name:", "diameter:", "core_fraction:", "inlet_velocity:", "gravity:",
                            "restitution:", "count:", "dem_dt:", "partitioner: slab",
                            "ghost_distance:", "directory: \"\"", "monitor_interval:"})
        EXPECT_NE(resolved.find(key), std::string::npos) << key << "\n" << resolved;
}

TEST(CaseFile, AutomaticDemStepIsKeptUntilTheAppResolvesIt) {
    const Case c = parseCase(std::string(minimal_case) + "  dem_dt: auto\n", "auto.yaml");
    EXPECT_TRUE(c.time.dem_dt_auto);
    EXPECT_EQ(c.time.dem_dt, 0.0);
    const std::string resolved = resolvedYaml(c);
    EXPECT_NE(resolved.find("dem_dt: auto"), std::string::npos) << resolved;
    EXPECT_TRUE(parseCase(resolved, "auto.yaml") == c);
    // A number stays a number, and the default is not automatic.
    EXPECT_FALSE(parseCase(minimal_case, "x.yaml").time.dem_dt_auto);
    EXPECT_EQ(parseCase(std::string(minimal_case) + "  dem_dt: 2.5e-6\n", "x.yaml").time.dem_dt,
              2.5e-6);
}

TEST(CaseFile, WallMaterialsAreOptionalAndEchoed) {
    // Unset walls take the particle's material: nothing is echoed for them.
    const Case plain = parseCase(minimal_case, "minimal.yaml");
    EXPECT_FALSE(plain.walls.tube || plain.walls.bottom || plain.walls.top);
    EXPECT_EQ(resolvedYaml(plain).find("walls:"), std::string::npos);
    const Case glass =
        parseCase(minimal_case, "minimal.yaml",
                  {"walls.tube={youngs_modulus: 6.3e+10, poisson_ratio: 0.2, friction: 0.2}"});
    ASSERT_TRUE(glass.walls.tube.has_value());
    EXPECT_FALSE(glass.walls.bottom || glass.walls.top);
    EXPECT_EQ(glass.walls.tube->friction, 0.2);
    EXPECT_EQ(glass.walls.tube->restitution, 0.5); // the default
    EXPECT_TRUE(parseCase(resolvedYaml(glass), "minimal.yaml") == glass) << resolvedYaml(glass);
    EXPECT_FALSE(glass == plain);
}

TEST(CaseFile, CommandLineOverridesReplaceOrAddKeys) {
    std::string text = minimal_case;
    text.insert(text.find("time:"), "  - name: sand\n    diameter: 0.001\n    density: 2650\n"
                                    "    youngs_modulus: 7.0e+10\n    poisson_ratio: 0.3\n");
    const Case c =
        parseCase(text, "x.yaml",
                  {"parallel.partitioner=metis", "fluid.density=998", "species[2].count=250",
                   "output.directory=runs/x", "gravity=[0, 0, -1]", "mesh.spec={core_cells: 4}"});
    EXPECT_EQ(c.parallel.partitioner, Partitioner::metis);
    EXPECT_EQ(c.fluid.density, 998.0); // exact: parsed from the same text
    ASSERT_EQ(c.species.size(), 2u);
    EXPECT_EQ(c.species[0].count, 0);
    EXPECT_EQ(c.species[1].count, 250);
    EXPECT_EQ(c.output.directory, "runs/x");
    EXPECT_EQ(c.gravity, Vec3(0.0, 0.0, -1.0));
    EXPECT_EQ(c.mesh.spec->core_cells, 4);
    EXPECT_EQ(c.mesh.spec->radial_cells, 8);
    // The echo holds what ran.
    EXPECT_TRUE(parseCase(resolvedYaml(c), "x.yaml") == c);
}

TEST(CaseFile, BadOverridesNameTheCommandLine) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"fluid.densty=1",
         "x.yaml (--set): unknown key 'fluid.densty' (did you mean 'fluid.density'?)"},
        {"fluid.density=-1",
         "x.yaml (--set): fluid.density = -1 is out of range: must be > 0 (kg/m³)"},
        {"species[3].count=1", "x.yaml (--set): 'species[3].count=1': the case has no species[3]"},
        {"species[0].count=1", "x.yaml (--set): 'species[0].count=1': 'species[0]' must be "
                               "NAME[N] with N from 1"},
        {"partitioner", "x.yaml (--set): 'partitioner' must be KEY=VALUE"},
        {"gravity=[0, 0]", "x.yaml (--set): gravity must be a list of 3 numbers"},
        {"mesh.spec={core_cells: 0}",
         "x.yaml (--set): mesh.spec.core_cells = 0 is out of range: must be in [1, 512]"},
        {"time.end=", "x.yaml (--set): key 'time.end' has no value"},
        {"time.end=[1", "x.yaml (--set): 'time.end=[1': malformed YAML value"},
        {"species[1].diameter=0.05", "x.yaml (--set): species[1].diameter = 0.05 must be smaller"},
    };
    for (const auto& [assignment, expected] : cases) {
        try {
            parseCase(minimal_case, "x.yaml", {assignment});
            ADD_FAILURE() << assignment << " was accepted";
        } catch (const InputError& error) {
            EXPECT_TRUE(std::string(error.what()).starts_with(expected))
                << assignment << ": " << error.what();
        }
    }
}

// The paper's runs are base.yaml plus a few keys each: case II at 0.164 m/s must come out as the
// paper's scene, with only its own keys changed.
TEST(CaseFile, PaperRunsLoadAsThePaperScene) {
    const std::string path = (source_dir / "cases/paper/II-0.164.yaml").string();
    const Case run = loadCase(path);
    EXPECT_EQ(run.name, "II-0.164"); // the base's name is never inherited
    ASSERT_TRUE(run.mesh.spec.has_value());
    EXPECT_EQ(run.mesh.spec->cellCount(), 32000);
    EXPECT_EQ(run.mesh.spec->diameter, 0.0254); // exact: copied from the file
    EXPECT_EQ(run.fluid.inlet_velocity, 0.164);
    ASSERT_EQ(run.species.size(), 2u);
    EXPECT_EQ(run.species[0].name, "alumina");
    EXPECT_EQ(run.species[0].diameter, 0.006);
    EXPECT_EQ(run.species[0].density, 3690.0);
    EXPECT_EQ(run.species[0].youngs_modulus, 300e9);
    EXPECT_EQ(run.species[0].poisson_ratio, 0.21);
    EXPECT_EQ(run.species[0].count, 150);
    EXPECT_EQ(run.species[1].name, "aluminum");
    EXPECT_EQ(run.species[1].diameter, 0.0048);
    EXPECT_EQ(run.species[1].density, 2760.0);
    EXPECT_EQ(run.species[1].youngs_modulus, 71e9);
    EXPECT_EQ(run.species[1].poisson_ratio, 0.34);
    EXPECT_EQ(run.species[1].count, 250);
    EXPECT_EQ(run.time.fluid_dt, 5e-4);
    EXPECT_TRUE(run.coupling.virtual_mass);
    EXPECT_EQ(run.largestParticleDiameter(), 0.006);

    // A base of a base: the run without virtual mass differs from case I only there.
    const Case novm = loadCase((source_dir / "cases/paper/I-0.164-novm.yaml").string());
    Case with_vm = loadCase((source_dir / "cases/paper/I-0.164.yaml").string());
    EXPECT_FALSE(novm.coupling.virtual_mass);
    with_vm.coupling.virtual_mass = false;
    with_vm.name = novm.name;
    with_vm.source_path = novm.source_path;
    EXPECT_TRUE(with_vm == novm);

    const Case again = parseCase(resolvedYaml(run), path);
    EXPECT_TRUE(again == run) << resolvedYaml(run);
}

TEST(CaseFile, DemoIsASmallCoupledRun) {
    const Case demo = loadCase((source_dir / "cases/demo.yaml").string());
    EXPECT_EQ(demo.name, "demo");
    EXPECT_TRUE(demo.physics.fluid && demo.physics.particles);
    ASSERT_TRUE(demo.mesh.spec.has_value());
    EXPECT_LE(demo.mesh.spec->cellCount(), 4000);
    EXPECT_GT(demo.time.settle, 0.0);
    ASSERT_EQ(demo.species.size(), 2u);
    EXPECT_EQ(demo.species[0].density, 3690.0);
    EXPECT_EQ(demo.species[1].density, 2760.0);
}

// `base:` merges maps key by key, lists of maps entry by entry, replaces other values, anchors
// the base's relative mesh paths to its own folder and refuses cycles and missing bases.
TEST(CaseFile, BaseFilesAreDeepMerged) {
    const std::filesystem::path folder =
        std::filesystem::path(TUBEBED_BINARY_DIR) / "test_config_base";
    std::filesystem::remove_all(folder);
    std::filesystem::create_directories(folder / "common/meshes");
    std::filesystem::create_directories(folder / "runs");
    writeText(folder / "common/meshes/tube.h5", "placeholder: only its existence is checked");
    writeText(folder / "common/base.yaml", R"(name: base
mesh: {file: meshes/tube.h5}
fluid: {density: 998, inlet_velocity: 0.1}
gravity: [0, 0, -9.8]
species:
  - {name: a, diameter: 0.006, density: 3690, youngs_modulus: 3.0e+8, poisson_ratio: 0.21, count: 10}
  - {name: b, diameter: 0.0048, density: 2760, youngs_modulus: 7.1e+7, poisson_ratio: 0.34, count: 20}
time: {end: 1.0, fluid_dt: 5.0e-4}
)");
    writeText(folder / "runs/run.yaml", R"(base: ../common/base.yaml
fluid: {inlet_velocity: 0.2}
gravity: [0, 0, -9.81]
species:
  - {count: 5}
  - {count: 7}
)");
    const Case run = loadCase((folder / "runs/run.yaml").string());
    EXPECT_EQ(run.name, "run");
    EXPECT_EQ(run.fluid.density, 998.0);      // kept from the base
    EXPECT_EQ(run.fluid.inlet_velocity, 0.2); // the run's own
    EXPECT_EQ(run.gravity.z(), -9.81);        // a list of numbers replaces the base's
    ASSERT_EQ(run.species.size(), 2u);
    EXPECT_EQ(run.species[0].name, "a");
    EXPECT_EQ(run.species[0].count, 5);
    EXPECT_EQ(run.species[1].count, 7);
    EXPECT_EQ(run.species[1].density, 2760.0);
    EXPECT_EQ(std::filesystem::path(run.mesh.file),
              std::filesystem::absolute(folder / "common/meshes/tube.h5").lexically_normal());

    // A list of maps of another length replaces the base's list.
    writeText(folder / "runs/one.yaml", R"(base: ../common/base.yaml
species:
  - {name: c, diameter: 0.005, density: 2500, youngs_modulus: 1.0e+8, poisson_ratio: 0.3, count: 3}
)");
    const Case one = loadCase((folder / "runs/one.yaml").string());
    ASSERT_EQ(one.species.size(), 1u);
    EXPECT_EQ(one.species[0].name, "c");

    const auto expectRefusal = [](const std::filesystem::path& path, const std::string& fragment) {
        try {
            loadCase(path.string());
            ADD_FAILURE() << path << " accepted, expected: " << fragment;
        } catch (const InputError& error) {
            EXPECT_NE(std::string(error.what()).find(fragment), std::string::npos) << error.what();
        }
    };
    writeText(folder / "runs/loop-a.yaml", "base: loop-b.yaml\n");
    writeText(folder / "runs/loop-b.yaml", "base: loop-a.yaml\n");
    expectRefusal(folder / "runs/loop-a.yaml", "includes itself");
    writeText(folder / "runs/missing.yaml", "base: nowhere.yaml\n");
    expectRefusal(folder / "runs/missing.yaml", "base = 'nowhere.yaml': no such case file");
    // A bad value inherited from the base names the key and says it may be in the base.
    writeText(folder / "runs/bad.yaml", "base: ../common/base.yaml\nspecies: [{count: -1}, {}]\n");
    expectRefusal(folder / "runs/bad.yaml", "(or its base): species[1].count = -1 is out of range");
    std::filesystem::remove_all(folder);
}

TEST(CaseFile, StockMeshSpecsLoad) {
    const MeshSpec reference = loadMeshSpec((source_dir / "mesh/tube-32k.yaml").string());
    EXPECT_EQ(reference.cellsPerLayer(), 320);
    EXPECT_EQ(reference.cellCount(), 32000);
    EXPECT_EQ(reference, defaultMeshSpec()); // the defaults are the reference mesh
    const MeshSpec coarse = loadMeshSpec((source_dir / "mesh/tube-4k.yaml").string());
    // Exact: the diameter is parsed from the same decimal text as the literal.
    EXPECT_EQ(coarse.cellsPerLayer(), 80);
    EXPECT_EQ(coarse.cellCount(), 4000);
    EXPECT_EQ(coarse.diameter, 0.0254);
}

TEST(CaseFile, MeshFileIsResolvedAgainstTheCaseFolder) {
    const std::filesystem::path folder =
        std::filesystem::path(TUBEBED_BINARY_DIR) / "test_config_mesh_file";
    std::filesystem::create_directories(folder / "meshes");
    writeText(folder / "meshes/tube.h5", "placeholder: only its existence is checked");
    std::string text = minimal_case;
    text.replace(text.find("spec: {}"), 8, "file: meshes/tube.h5");
    writeText(folder / "case.yaml", text);

    const Case c = loadCase((folder / "case.yaml").string());
    EXPECT_EQ(std::filesystem::path(c.mesh.file),
              std::filesystem::absolute(folder / "meshes/tube.h5").lexically_normal());
    EXPECT_FALSE(c.mesh.spec.has_value());
    // The resolved echo holds the absolute path, so it reads the same from another folder.
    const Case elsewhere = parseCase(resolvedYaml(c), c.source_path);
    EXPECT_TRUE(elsewhere == c);
    std::filesystem::remove_all(folder);
}

TEST(CaseFile, ReadmeIsTheGeneratedSchema) {
    const std::string committed = readText(source_dir / "cases/README.md");
    EXPECT_EQ(committed, schemaMarkdown())
        << "cases/README.md is stale: regenerate it with `tubebed check --schema > "
           "cases/README.md`";
    EXPECT_NE(committed.find("tubebed check --schema"), std::string::npos);
}

TEST(CaseFile, SchemaMarkdownListsEveryKey) {
    const std::string doc = schemaMarkdown();
    for (const char* key :
         {"`name`", "`mesh.file`", "`mesh.spec`", "`fluid.density`", "`gravity`", "`species`",
          "`time.end`", "`parallel.partitioner`", "`output.monitor_interval`",
          "`mesh.spec.core_fraction`", "`species[].poisson_ratio`", "`species[].count`"})
        EXPECT_NE(doc.find(key), std::string::npos) << key;
    EXPECT_NE(doc.find("| `time.end` | real | **required** | > 0 | s |"), std::string::npos);
    EXPECT_NE(doc.find("| `parallel.partitioner` | name | slab | slab, metis |"),
              std::string::npos);
}

TEST(Registry, PartitionerNames) {
    EXPECT_EQ(partitioners().find("metis"), Partitioner::metis);
    EXPECT_EQ(partitioners().find("slab"), Partitioner::slab);
    EXPECT_FALSE(partitioners().find("Slab").has_value()); // names are case-sensitive
    EXPECT_EQ(partitionerName(Partitioner::metis), "metis");
    EXPECT_EQ(partitioners().namesText(), "slab, metis");
}

} // namespace
} // namespace tubebed::config
