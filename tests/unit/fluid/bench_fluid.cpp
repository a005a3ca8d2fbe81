// tubebed-bench-fluid: the paper's single-phase setting on the O-grid tube, for the speed
// benchmark (jobs/bench/fluid.sh) and for the entrance-flow comparison with pisoFoam.
//
//   tubebed-bench-fluid [--core N] [--radial N] [--layers N] [--steps N] [--warmup N]
//                       [--dt s] [--momentum gauss_seidel|petsc] [--rebuild N]
//                       [--convection linear|limited_linear|linear_upwind|upwind]
//                       [--tight] [--probes FILE] [--probe-every N] [--write-foam DIR]
//                       [PETSc options, e.g. -pressure_pc_type hypre]
//
// Prints per-step wall time (median and mean over the timed steps), pressure iterations per
// solve, time per phase, and peak memory per rank. --probes writes t, the inlet pressure and
// the axial velocity on the axis at z = 0.1, 0.2, 0.4 m every --probe-every steps.
// --write-foam writes the mesh as an OpenFOAM polyMesh (constant/polyMesh) and exits.

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "fields/local_mesh.hpp"
#include "fluid/fluid_solver.hpp"
#include "linsolve/petsc_session.hpp"
#include "mesh/ogrid.hpp"
#include "parallel/communicator.hpp"
#include "parallel/halo.hpp"
#include "parallel/partition.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <sys/resource.h>
#include <vector>

using namespace tubebed;

namespace {

void writeFoamMesh(const mesh::Mesh& mesh, const std::string& case_dir) {
    const std::filesystem::path dir = std::filesystem::path(case_dir) / "constant" / "polyMesh";
    std::filesystem::create_directories(dir);
    const auto header = [](std::ofstream& out, const char* cls, const char* object,
                           const std::string& note = "") {
        out << "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       " << cls
            << ";\n";
        if (!note.empty())
            out << "    note        \"" << note << "\";\n";
        out << "    location    \"constant/polyMesh\";\n    object      " << object << ";\n}\n\n";
    };
    std::ofstream points(dir / "points");
    header(points, "vectorField", "points");
    points << mesh.numPoints() << "\n(\n" << std::setprecision(17);
    for (const Vec3& p : mesh.points())
        points << '(' << p.x() << ' ' << p.y() << ' ' << p.z() << ")\n";
    points << ")\n";
    // OpenFOAM: the right-hand rule of the face's vertices points out of the owner.
    std::ofstream faces(dir / "faces");
    header(faces, "faceList", "faces");
    faces << mesh.numFaces() << "\n(\n";
    for (GlobalId f = 0; f < mesh.numFaces(); ++f) {
        std::array<GlobalId, 4> v;
        for (int i = 0; i < 4; ++i)
            v[static_cast<std::size_t>(i)] =
                mesh.faceVertices()[static_cast<std::size_t>(4 * f + i)];
        const Vec3& a = mesh.points()[static_cast<std::size_t>(v[0])];
        const Vec3& b = mesh.points()[static_cast<std::size_t>(v[1])];
        const Vec3& c = mesh.points()[static_cast<std::size_t>(v[2])];
        if ((b - a).cross(c - a).dot(mesh.faceAreaVectors()[static_cast<std::size_t>(f)]) < 0)
            std::reverse(v.begin(), v.end());
        faces << "4(" << v[0] << ' ' << v[1] << ' ' << v[2] << ' ' << v[3] << ")\n";
    }
    faces << ")\n";
    const std::string note = "nPoints:" + std::to_string(mesh.numPoints()) +
                             " nCells:" + std::to_string(mesh.numCells()) +
                             " nFaces:" + std::to_string(mesh.numFaces()) +
                             " nInternalFaces:" + std::to_string(mesh.numInternalFaces());
    std::ofstream owner(dir / "owner");
    header(owner, "labelList", "owner", note);
    owner << mesh.numFaces() << "\n(\n";
    for (GlobalId o : mesh.owner())
        owner << o << '\n';
    owner << ")\n";
    std::ofstream neighbour(dir / "neighbour");
    header(neighbour, "labelList", "neighbour", note);
    neighbour << mesh.numInternalFaces() << "\n(\n";
    for (GlobalId n : mesh.neighbour())
        neighbour << n << '\n';
    neighbour << ")\n";
    std::ofstream boundary(dir / "boundary");
    header(boundary, "polyBoundaryMesh", "boundary");
    boundary << mesh::num_patches << "\n(\n";
    for (int p = 0; p < mesh::num_patches; ++p) {
        const auto patch = static_cast<mesh::Patch>(p);
        const mesh::PatchRange range = mesh.patchRange(patch);
        boundary << "    " << mesh::patchName(patch) << "\n    {\n        type            "
                 << (patch == mesh::Patch::wall ? "wall" : "patch") << ";\n        nFaces          "
                 << range.count << ";\n        startFace       " << range.start << ";\n    }\n";
    }
    boundary << ")\n";
}

long peakMemoryKiB() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_maxrss;
}

double median(std::vector<double> values) {
    if (values.empty())
        return 0.0;
    std::sort(values.begin(), values.end());
    return values[values.size() / 2];
}

} // namespace

int main(int argc, char** argv) {
    parallel::MpiSession mpi(argc, argv);
    const parallel::Communicator world;
    log().setRank(world.rank(), world.size());
    int core = 8, radial = 8, layers = 100, steps = 200, warmup = 50, probe_every = 20;
    int rebuild = -1;
    double dt = 5e-4;
    bool tight = false;
    std::string momentum = "gauss_seidel", convection = "linear", probes, write_foam;
    std::vector<char*> petsc_args{argv[0]};
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const auto next = [&]() -> std::string {
            if (i + 1 >= argc)
                throw InputError("missing value after " + arg);
            return argv[++i];
        };
        if (arg == "--core")
            core = std::stoi(next());
        else if (arg == "--radial")
            radial = std::stoi(next());
        else if (arg == "--layers")
            layers = std::stoi(next());
        else if (arg == "--steps")
            steps = std::stoi(next());
        else if (arg == "--warmup")
            warmup = std::stoi(next());
        else if (arg == "--dt")
            dt = std::stod(next());
        else if (arg == "--momentum")
            momentum = next();
        else if (arg == "--convection")
            convection = next();
        else if (arg == "--rebuild")
            rebuild = std::stoi(next());
        else if (arg == "--tight")
            tight = true;
        else if (arg == "--probes")
            probes = next();
        else if (arg == "--probe-every")
            probe_every = std::stoi(next());
        else if (arg == "--write-foam")
            write_foam = next();
        else
            petsc_args.push_back(argv[i]);
    }
    int petsc_argc = static_cast<int>(petsc_args.size());
    char** petsc_argv = petsc_args.data();
    linsolve::initialize(&petsc_argc, &petsc_argv);

    mesh::OGridSpec spec;
    spec.diameter = 0.0254;
    spec.length = 0.45;
    spec.core_cells = core;
    spec.radial_cells = radial;
    spec.axial_layers = layers;
    const mesh::Mesh mesh = mesh::buildOGrid(spec);
    if (!write_foam.empty()) {
        if (world.isRoot())
            writeFoamMesh(mesh, write_foam);
        return 0;
    }
    const parallel::CsrGraph graph = fields::cellGraph(mesh);
    const parallel::Partition partition = parallel::partitionSlabs(
        mesh.numLayers(), static_cast<int>(mesh.cellsPerLayer()), world.size());
    const auto plan = parallel::HaloPlan::build(world, graph, partition, 1);
    const fields::LocalMesh local(mesh, partition, plan, world);

    fluid::FluidSettings settings; // defaults: the paper's setting and the peer's tolerances
    settings.dt = dt;
    settings.momentum_solver = fluid::momentumSolverFromName(momentum);
    settings.convection = fluid::convectionSchemeFromName(convection);
    if (rebuild >= 0)
        settings.pressure_rebuild_interval = rebuild;
    if (tight) {
        settings.pressure_absolute_tolerance = 1e-15;
        settings.pressure_relative_tolerance = 1e-12;
        settings.pressure_final_relative_tolerance = 1e-12;
        settings.momentum_absolute_tolerance = 1e-15;
        settings.momentum_relative_tolerance = 1e-12;
        settings.momentum_max_iterations = 200;
    }
    fluid::FluidSolver solver(local, settings);
    solver.setVelocity(fields::VectorField(static_cast<std::size_t>(local.numLocal()),
                                           Vec3(0, 0, settings.inlet_velocity)));

    // Probe cells on the axis: the owned cell containing (0, 0, z), if any.
    const std::vector<Real> probe_z{0.1, 0.2, 0.4};
    std::vector<int> probe_local;
    for (Real z : probe_z) {
        // Off the exact axis by a hair: the axis is a vertex of the core block.
        const GlobalId cell = mesh.locate(Vec3(1e-7, 1e-7, z));
        probe_local.push_back(cell >= 0 ? plan.localOf(cell) : -1);
        if (probe_local.back() >= local.numOwned())
            probe_local.back() = -1;
    }
    std::ofstream probe_out;
    if (!probes.empty() && world.isRoot()) {
        probe_out.open(probes);
        probe_out << "# t p_inlet_Pa uz(z=0.1) uz(z=0.2) uz(z=0.4) mass_imbalance\n";
    }

    if (world.isRoot())
        std::printf("tubebed fluid: %lld cells, %d rank(s), pressure %s, momentum %s, "
                    "convection %s\n",
                    static_cast<long long>(mesh.numCells()), world.size(),
                    solver.pressureSolverName().c_str(), momentum.c_str(), convection.c_str());
    std::vector<double> step_seconds;
    double sum_momentum = 0, sum_assembly = 0, sum_solve = 0, sum_correction = 0, sum_total = 0;
    long pressure_iterations = 0, pressure_solves = 0, first_its = 0, final_its = 0;
    Real worst_mass = 0.0;
    double cpu_start = 0.0;
    for (int s = 1; s <= warmup + steps; ++s) {
        if (s == warmup + 1)
            cpu_start = cpuSeconds();
        const fluid::StepReport report = solver.step();
        if (s > warmup) {
            step_seconds.push_back(world.max(report.seconds_total));
            sum_momentum += report.seconds_momentum;
            sum_assembly += report.seconds_pressure_assembly;
            sum_solve += report.seconds_pressure_solve;
            sum_correction += report.seconds_correction;
            sum_total += report.seconds_total;
            pressure_iterations += report.pressureIterations();
            pressure_solves += static_cast<long>(report.pressure.size());
            first_its += report.pressure.front().iterations;
            final_its += report.pressure.back().iterations;
            worst_mass = std::max(worst_mass, std::abs(report.mass_imbalance));
        }
        if (!probes.empty() && s % probe_every == 0) {
            std::vector<double> values(probe_z.size(), 0.0);
            for (std::size_t k = 0; k < probe_z.size(); ++k)
                if (probe_local[k] >= 0)
                    values[k] = solver.velocity()[static_cast<std::size_t>(probe_local[k])].z();
            world.sumInPlace(values);
            if (world.isRoot()) {
                probe_out << std::setprecision(8) << report.time << ' ' << report.inlet_pressure;
                for (double v : values)
                    probe_out << ' ' << v;
                probe_out << ' ' << report.mass_imbalance << '\n';
            }
        }
        if (s == 1 || s % 500 == 0)
            logInfo() << report.format();
    }
    const double n = std::max(1, steps);
    const double cpu_per_step = world.max((cpuSeconds() - cpu_start) / n);
    const long memory = world.max(static_cast<std::int64_t>(peakMemoryKiB()));
    if (world.isRoot()) {
        std::printf("steps timed: %d (after %d warm-up)\n", steps, warmup);
        std::printf("wall per step: median %.3f ms, mean %.3f ms\n", 1e3 * median(step_seconds),
                    1e3 * sum_total / n);
        std::printf("CPU time per step (max over ranks): %.3f ms\n", 1e3 * cpu_per_step);
        std::printf("pressure iterations per solve: %.2f (first corrector %.2f, final %.2f)\n",
                    static_cast<double>(pressure_iterations) / std::max(1L, pressure_solves),
                    first_its / n, final_its / n);
        std::printf("phases per step (rank 0): momentum %.3f ms, pressure assembly %.3f ms, "
                    "pressure solve %.3f ms, correction %.3f ms\n",
                    1e3 * sum_momentum / n, 1e3 * sum_assembly / n, 1e3 * sum_solve / n,
                    1e3 * sum_correction / n);
        std::printf("largest |mass imbalance| per step: %.3e of the through-flow\n", worst_mass);
        std::printf("peak memory per rank (max over ranks): %.1f MB\n", memory / 1024.0);
        std::printf("RESULT ms_per_step=%.4f\n", 1e3 * median(step_seconds));
    }
    return 0;
}
