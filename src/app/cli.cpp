#include "app/cli.hpp"

#include "app/domain.hpp"
#include "app/physics_report.hpp"
#include "app/selftest.hpp"
#include "app/simulation.hpp"
#include "config/case.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "parallel/communicator.hpp"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace tubebed::app {
namespace {

constexpr const char* main_help =
    R"(tubebed - CFD-DEM simulator for liquid-fluidized beds in narrow tubes

usage:
  tubebed run CASE.yaml [-o RUN_DIR] [--restart RUN_DIR | --from RUN_DIR] [--set KEY=VALUE ...]
  tubebed check CASE.yaml [--no-cost] [--set KEY=VALUE ...]
                                  validate, print the resolved case, the physics it
                                  switches on and their measured cost per step
  tubebed check --schema                          print every case key (Markdown)
  tubebed selftest CASE.yaml [--set KEY=VALUE ...]
                                  check every communication path on the case's mesh and
                                  partition (run it under mpirun on a new machine)
  tubebed --help | --version

Run under MPI for several ranks: mpirun -n 4 tubebed run CASE.yaml
Exit status: 0 success, 1 usage error, 2 input error, 3 run fault, 4 stopped on request
(SIGTERM/SIGUSR1) after a checkpoint: continue with --restart.
'tubebed run --help' lists the run options.
)";

constexpr const char* run_help = R"(usage: tubebed run CASE.yaml [options]

options:
  -o, --output RUN_DIR   run folder (default: output.directory of the case, else runs/<name>)
  --restart RUN_DIR      continue the run in RUN_DIR from its checkpoint
  --from RUN_DIR         start the flow from the settled bed of another run (its settled.h5),
                         without a settling stage of its own
  --set KEY=VALUE        override one case key, e.g. --set parallel.partitioner=metis
                         (repeatable; the value is YAML, validated like the file)
  -v, --verbose          log every step: pressure iterations per solve, residuals, void
                         fraction and momentum balance (into log.txt and the terminal)
  -h, --help             this text

The run folder receives case.yaml (the resolved case) and log.txt.
)";

constexpr const char* check_help =
    R"(usage: tubebed check CASE.yaml [--no-cost] [--set KEY=VALUE ...]
       tubebed check --schema

Validates the case file (the schema, and what a run checks before its first step: the mesh
against the beads, the insertion zones, the DEM step against the Hertz contact times, the
coupling's models and sub-steps) and prints it resolved (every default filled in), followed by comment
lines listing the physics the scene switches on (fluid, particles, each fluid force, rotation
and contact history), warnings about models it enables but cannot need, and what each part
costs per step, measured by a short calibration run of the scene on the ranks given (a few
seconds; --no-cost skips it). Exit status 2 and a one-line message naming the key, value and
allowed range on bad input.
)";

struct UsageError {
    std::string message;
};

struct CommandLine {
    std::string command;
    std::string case_path;
    std::string run_dir;
    std::string restart_dir;
    std::string from_dir;
    std::vector<std::string> overrides;
    bool help = false;
    bool schema = false;
    bool measure_cost = true; // check: the calibration run
    bool verbose = false;     // run: every step logged
};

CommandLine parseCommandLine(int argc, char** argv) {
    CommandLine line;
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty())
        throw UsageError{"no command given"};
    std::size_t i = 0;
    const std::string first = args[i++];
    if (first == "-h" || first == "--help" || first == "help") {
        line.help = true;
        return line;
    }
    if (first == "--version") {
        line.command = "version";
        return line;
    }
    if (first != "run" && first != "check" && first != "selftest")
        throw UsageError{"unknown command '" + first + "' (allowed: run, check, selftest)"};
    line.command = first;
    auto value_of = [&](const std::string& flag) {
        if (i >= args.size())
            throw UsageError{"option " + flag + " needs a value"};
        return args[i++];
    };
    while (i < args.size()) {
        const std::string arg = args[i++];
        if (arg == "-h" || arg == "--help")
            line.help = true;
        else if (line.command == "run" && (arg == "-o" || arg == "--output"))
            line.run_dir = value_of(arg);
        else if (line.command == "run" && arg == "--restart")
            line.restart_dir = value_of(arg);
        else if (line.command == "run" && arg == "--from")
            line.from_dir = value_of(arg);
        else if (line.command == "run" && (arg == "-v" || arg == "--verbose"))
            line.verbose = true;
        else if (arg == "--set") {
            const std::string assignment = value_of(arg);
            if (assignment.find('=') == std::string::npos)
                throw UsageError{"--set needs KEY=VALUE, got '" + assignment + "'"};
            line.overrides.push_back(assignment);
        } else if (line.command == "check" && arg == "--schema")
            line.schema = true;
        else if (line.command == "check" && arg == "--no-cost")
            line.measure_cost = false;
        else if (!arg.empty() && arg[0] == '-')
            throw UsageError{"unknown option '" + arg + "' for '" + line.command + "'"};
        else if (line.case_path.empty())
            line.case_path = arg;
        else
            throw UsageError{"more than one case file given ('" + line.case_path + "', '" + arg +
                             "')"};
    }
    if (!line.help && !line.schema && line.case_path.empty())
        throw UsageError{"'" + line.command + "' needs a case file"};
    return line;
}

std::string defaultRunDir(const config::Case& simulation_case) {
    if (!simulation_case.output.directory.empty())
        return simulation_case.output.directory;
    return (std::filesystem::path("runs") / simulation_case.name).string();
}

int runCommand(const CommandLine& line, const parallel::Communicator& comm) {
    if (line.command == "version") {
        logInfo() << "tubebed " << TUBEBED_VERSION;
        return 0;
    }
    if (line.command == "check" && line.schema) {
        if (comm.rank() == 0)
            std::cout << config::schemaMarkdown();
        return 0;
    }
    std::string dem_step_choice;
    const config::Case simulation_case =
        withDemStepResolved(config::loadCase(line.case_path, line.overrides), &dem_step_choice);
    if (line.command == "check") {
        checkBeforeRun(simulation_case); // a case the run would refuse prints nothing but why
        // Standard output is the resolved case, read back by tools: the choice as a comment.
        if (comm.rank() == 0)
            std::cout << config::resolvedYaml(simulation_case)
                      << (dem_step_choice.empty() ? "" : "# " + dem_step_choice + "\n")
                      << std::flush;
        const std::string report = physicsReport(simulation_case, comm, line.measure_cost);
        if (comm.rank() == 0)
            std::cout << report;
        return 0;
    }
    if (line.command == "selftest") {
        if (!dem_step_choice.empty())
            logInfo() << dem_step_choice;
        const Domain domain = buildDomain(simulation_case, comm);
        runSelfTest(simulation_case, domain, comm);
        return 0;
    }
    // A restart continues in the run's own folder.
    const std::string run_dir = !line.restart_dir.empty() ? line.restart_dir
                                : line.run_dir.empty()    ? defaultRunDir(simulation_case)
                                                          : line.run_dir;
    if (!line.restart_dir.empty() && !line.from_dir.empty())
        throw UsageError{"--restart and --from exclude each other"};
    if (line.verbose)
        log().setLevel(LogLevel::debug);
    Simulation simulation(simulation_case, comm, run_dir, line.restart_dir, line.from_dir);
    if (!dem_step_choice.empty())
        simulation.addStartNote(dem_step_choice);
    return simulation.run() ? 0 : exit_stopped;
}

} // namespace

int tubebedMain(int argc, char** argv) {
    parallel::MpiSession session(argc, argv);
    const parallel::Communicator comm; // MPI_COMM_WORLD
    log().setRank(comm.rank(), comm.size());
    try {
        const CommandLine line = parseCommandLine(argc, argv);
        if (line.help) {
            if (comm.rank() == 0)
                std::cout << (line.command == "run"     ? run_help
                              : line.command == "check" ? check_help
                                                        : main_help);
            return 0;
        }
        return runCommand(line, comm);
    } catch (const UsageError& error) {
        if (comm.rank() == 0)
            std::cerr << "tubebed: " << error.message << "\n" << main_help;
        return 1;
    } catch (const InputError& error) {
        // Every rank reads the same input, so rank 0 alone speaks for all of them.
        if (comm.rank() == 0)
            std::cerr << "error: " << error.what() << '\n';
        return exit_input_error;
    } catch (const Fault& error) {
        log().error(error.what());
        // Other ranks may be waiting in a collective. A lone rank returns instead: Open MPI's
        // singleton abort prints a spurious error of its own.
        if (comm.size() > 1)
            comm.abort(exit_fault);
        return exit_fault;
    } catch (const std::exception& error) {
        log().error(std::string("internal error: ") + error.what());
        if (comm.size() > 1)
            comm.abort(exit_fault);
        return exit_fault;
    }
}

} // namespace tubebed::app
