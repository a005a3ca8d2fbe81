// The crash test of the output files: `write FOLDER MODE` (under mpiexec) writes particle and
// field snapshots and monitor rows and is then killed with SIGKILL, as a batch system or the
// out-of-memory killer would; `check FOLDER MODE` (serial) then reads what is left.
// MODE between: killed right after the third complete snapshot; exactly three must be there.
// MODE during: killed by a timer while snapshots are being written one after the other, so
// almost surely in the middle of one; at least three complete ones must be readable, every
// snapshot that is complete (has its `time`) must hold exact data, and the XDMF sidecars may
// only list complete snapshots. Both commit each particle snapshot at once (commit lag 0).
// MODE batched: as between, with the particle snapshots committed only by an explicit commit()
// after the second: exactly those two must be readable (a killed run keeps what was committed),
// and the three field snapshots. Exit status 0 = pass; failures are printed.
// TUBEBED_CRASH_DELAY_US sets the timer of MODE during (default 40 000 µs); kill_scan.sh next
// to this file scans it to find the moments at which a kill damages a file.

#include "h5_read.hpp"
#include "io/field_writer.hpp"
#include "io/monitor.hpp"
#include "io/particle_writer.hpp"
#include "parallel/communicator.hpp"
#include "xml_check.hpp"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace tubebed;

constexpr GlobalId particles_per_rank = 20000; // ~3 MB per snapshot: a write takes a while
constexpr int layers = 40, cells_per_layer = 25;
constexpr int max_snapshots = 25;
constexpr int committed_when_batched = 2;
constexpr int complete_before_kill = 3;

double particleValue(GlobalId id, std::int64_t step, int component) {
    return static_cast<double>(id) + 1.0e6 * static_cast<double>(step) + 0.25 * component;
}
double cellValue(GlobalId cell, std::int64_t step) {
    return static_cast<double>(cell) * 0.5 + static_cast<double>(step);
}
double timeOf(std::int64_t step) {
    return 0.01 * static_cast<double>(step);
}

int write(const fs::path& folder, const std::string& mode) {
    const parallel::Communicator comm;
    if (comm.isRoot())
        fs::create_directories(folder);
    comm.barrier();
    const GlobalId first_id = particles_per_rank * comm.rank();
    std::vector<GlobalId> id(particles_per_rank);
    std::vector<std::int32_t> species(particles_per_rank, 1);
    std::vector<Real> radius(particles_per_rank, 0.003);
    std::vector<Vec3> position(particles_per_rank), zero(particles_per_rank, Vec3::Zero());
    // A mesh of unit cubes: the geometry does not matter here, only that it is written once.
    std::vector<Vec3> points;
    std::vector<GlobalId> vertices;
    for (int k = 0; k <= layers; ++k)
        for (int i = 0; i <= cells_per_layer; ++i)
            for (int j = 0; j <= 1; ++j)
                points.emplace_back(i, j, k);
    auto point = [](int i, int j, int k) {
        return static_cast<GlobalId>((k * (cells_per_layer + 1) + i) * 2 + j);
    };
    for (int k = 0; k < layers; ++k)
        for (int i = 0; i < cells_per_layer; ++i)
            for (int top = 0; top < 2; ++top)
                for (const auto& [di, dj] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}})
                    vertices.push_back(point(i + di, dj, k + top));
    const GlobalId num_cells = layers * cells_per_layer;
    std::vector<GlobalId> cells;
    for (GlobalId c = num_cells * comm.rank() / comm.size();
         c < num_cells * (comm.rank() + 1) / comm.size(); ++c)
        cells.push_back(c);
    std::vector<Real> eps(cells.size()), p(cells.size());
    std::vector<Vec3> velocity(cells.size(), Vec3::Zero());

    io::ParticleWriter particle_writer(comm, (folder / "particles.h5").string(), "name: crash\n");
    const bool batched = mode == "batched";
    particle_writer.setCommitLag(batched ? 3600.0 : 0.0);
    io::FieldWriter field_writer(comm, (folder / "fields.h5").string(), "name: crash\n", points,
                                 vertices);
    io::MonitorWriter monitor(comm, (folder / "monitor.csv").string());
    for (std::int64_t step = 0; step < max_snapshots; ++step) {
        if (step == complete_before_kill) {
            if (mode == "between" || batched)
                std::raise(SIGKILL);
            // Every rank dies at once a moment later, whatever it is doing then.
            // The delay can be set to scan for the moments at which a kill corrupts a file.
            const char* delay = std::getenv("TUBEBED_CRASH_DELAY_US");
            const long delay_us = delay != nullptr ? std::atol(delay) : 40000;
            std::thread([delay_us] {
                std::this_thread::sleep_for(std::chrono::microseconds(delay_us));
                std::raise(SIGKILL);
            }).detach();
        }
        for (GlobalId k = 0; k < particles_per_rank; ++k) {
            id[static_cast<std::size_t>(k)] = first_id + k;
            const GlobalId i = first_id + k;
            position[static_cast<std::size_t>(k)] = {
                particleValue(i, step, 0), particleValue(i, step, 1), particleValue(i, step, 2)};
        }
        particle_writer.write(step, timeOf(step),
                              {id, species, radius, position, zero, zero, zero, zero});
        if (batched && step == committed_when_batched - 1)
            particle_writer.commit();
        for (std::size_t k = 0; k < cells.size(); ++k)
            eps[k] = p[k] = cellValue(cells[k], step);
        field_writer.write(step, timeOf(step), {cells, eps, velocity, p});
        io::MonitorRow row;
        row.time = timeOf(step);
        monitor.write(row);
    }
    std::cerr << "the writer was not killed\n";
    return 0; // the driver script fails the test on a clean exit
}

int failures = 0;
void expect(bool condition, const std::string& what) {
    if (!condition) {
        std::cerr << "FAILED: " << what << '\n';
        ++failures;
    }
}

// Times of the snapshots listed in an XDMF sidecar.
std::vector<double> xdmfTimes(const fs::path& path) {
    std::ifstream in(path);
    std::ostringstream text;
    text << in.rdbuf();
    std::vector<double> times;
    for (const testing::XmlElement& element : testing::parseXml(text.str()))
        if (element.name == "Time")
            times.push_back(std::stod(element.attributes.at("Value")));
    return times;
}

int check(const fs::path& folder, const std::string& mode, int ranks) {
    const GlobalId num_particles = particles_per_rank * ranks;
    std::vector<double> particle_times, field_times;
    {
        const testing::H5File file((folder / "particles.h5").string());
        for (const std::string& group : file.members("/")) {
            if (!file.hasAttribute(group, "time"))
                continue; // the snapshot in flight
            const std::int64_t step = std::stoll(group.substr(5));
            particle_times.push_back(file.doubleAttribute(group, "time"));
            expect(particle_times.back() == timeOf(step), group + " time");
            const std::vector<std::int64_t> ids = file.readInt64(group + "/id");
            const std::vector<double> position = file.readDoubles(group + "/position");
            expect(static_cast<GlobalId>(ids.size()) == num_particles, group + " particle count");
            std::vector<char> seen(static_cast<std::size_t>(num_particles), 0);
            for (std::size_t row = 0; row < ids.size() && row * 3 + 2 < position.size(); ++row) {
                const bool valid = ids[row] >= 0 && ids[row] < num_particles &&
                                   !seen[static_cast<std::size_t>(ids[row])];
                expect(valid, group + " id " + std::to_string(ids[row]) + " once");
                if (!valid)
                    break;
                seen[static_cast<std::size_t>(ids[row])] = 1;
                for (int c = 0; c < 3; ++c)
                    if (position[row * 3 + static_cast<std::size_t>(c)] !=
                        particleValue(ids[row], step, c)) {
                        expect(false, group + " position of id " + std::to_string(ids[row]));
                        row = ids.size();
                        break;
                    }
            }
        }
    }
    {
        const testing::H5File file((folder / "fields.h5").string());
        for (const std::string& group : file.members("/")) {
            if (group == "mesh" || !file.hasAttribute(group, "time"))
                continue;
            const std::int64_t step = std::stoll(group.substr(5));
            field_times.push_back(file.doubleAttribute(group, "time"));
            const std::vector<double> eps = file.readDoubles(group + "/eps");
            expect(eps.size() == static_cast<std::size_t>(layers * cells_per_layer),
                   group + " cell count");
            for (std::size_t c = 0; c < eps.size(); ++c)
                if (eps[c] != cellValue(static_cast<GlobalId>(c), step)) {
                    expect(false, group + " eps of cell " + std::to_string(c));
                    break;
                }
        }
    }
    std::cout << mode << ": " << particle_times.size() << " complete particle and "
              << field_times.size() << " complete field snapshots readable\n";
    if (mode == "between") {
        expect(particle_times.size() == complete_before_kill, "exactly 3 particle snapshots");
        expect(field_times.size() == complete_before_kill, "exactly 3 field snapshots");
    } else if (mode == "batched") {
        expect(particle_times.size() == committed_when_batched,
               "exactly the 2 committed particle snapshots");
        expect(field_times.size() == complete_before_kill, "exactly 3 field snapshots");
    } else {
        expect(particle_times.size() >= complete_before_kill, "at least 3 particle snapshots");
        expect(field_times.size() >= complete_before_kill, "at least 3 field snapshots");
    }
    // The sidecars list complete snapshots only: all of them, or all but the last (killed
    // between the flush and the rewrite of the sidecar).
    for (const auto& [name, times] :
         {std::pair{"particles.xdmf", particle_times}, std::pair{"fields.xdmf", field_times}}) {
        const std::vector<double> listed = xdmfTimes(folder / name);
        const bool prefix = listed.size() <= times.size() && listed.size() + 1 >= times.size() &&
                            std::equal(listed.begin(), listed.end(), times.begin());
        expect(prefix, std::string(name) + " lists the complete snapshots (" +
                           std::to_string(listed.size()) + " of " + std::to_string(times.size()) +
                           ")");
    }
    // monitor.csv: the header and one whole row per step written.
    std::ifstream monitor(folder / "monitor.csv");
    std::string line;
    std::getline(monitor, line);
    expect(line == io::monitorHeader(), "monitor.csv header");
    const auto commas = std::count(line.begin(), line.end(), ',');
    int rows = 0;
    while (std::getline(monitor, line))
        rows += std::count(line.begin(), line.end(), ',') == commas ? 1 : 0;
    expect(rows >= complete_before_kill, "monitor.csv rows");
    return failures == 0 ? 0 : 1;
}

} // namespace

int main(int argc, char** argv) {
    if (argc == 5 && std::string(argv[1]) == "check")
        return check(argv[2], argv[3], std::stoi(argv[4]));
    if (argc == 4 && std::string(argv[1]) == "write") {
        tubebed::parallel::MpiSession mpi(argc, argv);
        try {
            return write(argv[2], argv[3]);
        } catch (const std::exception& error) {
            std::cerr << "io_crash_tool: " << error.what() << '\n';
            return 1;
        }
    }
    std::cerr << "usage: io_crash_tool write FOLDER between|during|batched (under mpiexec)\n"
                 "       io_crash_tool check FOLDER between|during|batched RANKS\n";
    return 2;
}
