// Cost of the output at the reference scene's sizes: case II (400 particles, snapshots every
// 0.01 s) and the 32 000-cell mesh (fields every 0.1 s). Run under mpiexec: writes
// FOLDER/particles.h5 and fields.h5 and prints the mean wall time of a particle snapshot, of
// a field snapshot, and the output time per simulated second.
// Usage: mpiexec -n 2 io_output_benchmark FOLDER [particles] [cells per layer] [layers]
//        [particle snapshots] [field snapshots]   (defaults 400 320 100 200 20)

#include "io/field_writer.hpp"
#include "io/particle_writer.hpp"
#include "parallel/communicator.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

using namespace tubebed;

int main(int argc, char** argv) {
    parallel::MpiSession mpi(argc, argv);
    const parallel::Communicator comm;
    if (argc < 2) {
        std::fprintf(stderr, "usage: io_output_benchmark FOLDER [particles] [cells/layer] [layers] "
                             "[particle snapshots] [field snapshots]\n");
        return 2;
    }
    const std::filesystem::path folder = argv[1];
    const GlobalId particles = argc > 2 ? std::stoll(argv[2]) : 400;
    const int per_layer = argc > 3 ? std::stoi(argv[3]) : 320;
    const int layers = argc > 4 ? std::stoi(argv[4]) : 100;
    if (comm.isRoot())
        std::filesystem::create_directories(folder);
    comm.barrier();

    std::vector<GlobalId> id;
    for (GlobalId i = comm.rank(); i < particles; i += comm.size())
        id.push_back(i);
    const std::size_t n = id.size();
    std::vector<std::int32_t> species(n, 1);
    std::vector<Real> radius(n, 0.003);
    std::vector<Vec3> vectors(n, Vec3(0.001, 0.002, 0.05));

    // A row of hexahedra per layer: the geometry does not matter for the cost, the sizes do.
    std::vector<Vec3> points;
    std::vector<GlobalId> vertices;
    for (int k = 0; k <= layers; ++k)
        for (int i = 0; i <= per_layer; ++i)
            for (int j = 0; j <= 1; ++j)
                points.emplace_back(i, j, k);
    for (int k = 0; k < layers; ++k)
        for (int i = 0; i < per_layer; ++i)
            for (int top = 0; top < 2; ++top)
                for (const auto& [di, dj] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}})
                    vertices.push_back(
                        static_cast<GlobalId>(((k + top) * (per_layer + 1) + i + di) * 2 + dj));
    const GlobalId cells = static_cast<GlobalId>(per_layer) * layers;
    std::vector<GlobalId> owned;
    for (GlobalId c = cells * comm.rank() / comm.size();
         c < cells * (comm.rank() + 1) / comm.size(); ++c)
        owned.push_back(c);
    std::vector<Real> eps(owned.size(), 0.6), p(owned.size(), 100.0);
    std::vector<Vec3> velocity(owned.size(), Vec3(0, 0, 0.2));

    using Clock = std::chrono::steady_clock;
    const std::string case_text(3000, '#'); // about the size of a resolved case
    io::ParticleWriter particle_writer(comm, (folder / "particles.h5").string(), case_text);
    io::FieldWriter field_writer(comm, (folder / "fields.h5").string(), case_text, points,
                                 vertices);
    const int particle_snapshots = argc > 5 ? std::stoi(argv[5]) : 200;
    const int field_snapshots = argc > 6 ? std::stoi(argv[6]) : 20;
    comm.barrier();
    auto start = Clock::now();
    for (int s = 0; s < particle_snapshots; ++s)
        particle_writer.write(s, 0.01 * s,
                              {id, species, radius, vectors, vectors, vectors, vectors, vectors});
    comm.barrier();
    const double particle_seconds =
        std::chrono::duration<double>(Clock::now() - start).count() / particle_snapshots;
    start = Clock::now();
    for (int s = 0; s < field_snapshots; ++s)
        field_writer.write(s, 0.1 * s, {owned, eps, velocity, p});
    comm.barrier();
    const double field_seconds =
        std::chrono::duration<double>(Clock::now() - start).count() / field_snapshots;
    if (comm.isRoot())
        std::printf("%d ranks: particle snapshot (%lld particles) %.3f ms, field snapshot (%lld "
                    "cells) %.3f ms; output per simulated second (100 + 10 snapshots) %.3f s\n",
                    comm.size(), static_cast<long long>(particles), 1e3 * particle_seconds,
                    static_cast<long long>(cells), 1e3 * field_seconds,
                    100 * particle_seconds + 10 * field_seconds);
    return 0;
}
