#pragma once
// The Simulation object: builds the modules from the case and owns the run. It is the one place
// that decides when to communicate (STYLE.md b1); the modules it drives never call MPI.
//
// The fluid solver, the DEM and the coupling are not part of this version. A run therefore
// meshes and decomposes the tube, places the case's particles, and drives every communication
// path once (halo exchange, migration, ghost build, gather, scatter-add), checking each result
// against what it must be, and prints the summary. It stops with a Fault if any check fails.

#include "config/case.hpp"
#include "mesh/mesh.hpp"
#include "parallel/communicator.hpp"
#include "parallel/halo.hpp"
#include "parallel/partition.hpp"
#include "particles/store.hpp"

#include <optional>
#include <string>

namespace tubebed::app {

class Simulation {
public:
    Simulation(config::Case simulation_case, const parallel::Communicator& comm,
               std::string run_dir);
    void run();

private:
    void prepareRunDir();
    void buildMesh();
    void decompose();
    void placeParticles();
    void checkHaloExchange() const;
    void checkParticleExchange();
    void printSummary(double wall_seconds) const;

    config::Case case_;
    const parallel::Communicator& comm_;
    std::string run_dir_;
    std::optional<mesh::Mesh> mesh_; // built in run(): a Mesh has no empty state
    parallel::CsrGraph graph_;
    parallel::Partition partition_;
    parallel::HaloPlan halo_;
    particles::ParticleStore particles_;
    std::int64_t ghosts_built_ = 0;
};

} // namespace tubebed::app
