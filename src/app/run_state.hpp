#pragma once
// What every run driver (coupled, fluid-only, DEM-only) shares to stop cleanly and continue:
// the stop request a batch system's signal makes, the particle and fluid arrays of
// checkpoint.h5 (docs/output.md), the kind of run a checkpoint belongs to, and the trimming of
// CSV rows that a restart writes again.

#include "app/domain.hpp"
#include "config/case.hpp"
#include "dem/dem_system.hpp"
#include "fluid/fluid_solver.hpp"
#include "io/checkpoint.hpp"
#include "io/particle_writer.hpp"
#include "parallel/communicator.hpp"
#include "particles/store.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace tubebed::app {

// While one lives, SIGTERM and SIGUSR1 (what batch systems send before the time limit) only
// set a flag that the loops check; at its end both signals are theirs again.
class StopSignals {
public:
    StopSignals();
    ~StopSignals();
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;
};
// Has any rank received SIGTERM or SIGUSR1 since the StopSignals was made? Collective.
bool stopRequested(const parallel::Communicator& comm);

// Steps between periodic checkpoints (output.checkpoint_interval); 0: none.
std::int64_t stepsBetweenCheckpoints(Real checkpoint_interval, Real time_step);

// What a run folder holds of an earlier run when this one begins.
enum class RunStartKind {
    continued,       // --restart: its checkpoint and settled bed belong to this run
    fresh,           // a new run in the folder: an earlier run's checkpoint.h5 and settled.h5 go
    fresh_from_here, // a new run --from this very folder: its settled.h5 is the start, it stays
};

// Collective: RUN_DIR/case.yaml, the case as resolved (every default filled in), and for a fresh
// run the earlier run's checkpoint.h5 and settled.h5 removed (a later --restart or --from would
// otherwise take up a state that is not this run's; the log says so). Called once every check of
// the start has passed, so that a refused start (a restart with a bad --set, a DEM step too long
// for the contact law) leaves the run folder as it was.
void beginRunFolder(const config::Case& c, const parallel::Communicator& comm,
                    const std::string& run_dir, RunStartKind kind);

// Drops the rows of a CSV file (header kept) whose time (column `time_column`, from 0) is beyond
// `time`: a restarted run writes them again. Rank 0 only.
void truncateRowsAfter(const std::string& path, int time_column, Real time);

// Which halves of the physics wrote a checkpoint; a restart must be of the same kind.
enum class RunKind { coupled, fluid_only, dem_only };
void markRunKind(io::CheckpointData& data, RunKind kind);
// Throws InputError naming both kinds when `data` was written by another kind of run.
// Checkpoints written before the mark existed are coupled ones.
void requireRunKind(const io::CheckpointData& data, RunKind kind, const std::string& where);

// Every owned particle of every rank (gathered on all): the columns a step reads, with the
// contact history (store it first: DemSystem::storeHistory) and the held fluid force. Collective.
void addParticleArrays(const parallel::Communicator& comm, const particles::ParticleStore& store,
                       io::CheckpointData& data);
// Adds to the empty store the checkpoint's particles whose centres lie in this rank's cells;
// InputError when some lie in no rank's cells (another mesh). Collective.
void restoreParticleArrays(const io::CheckpointData& data, const Domain& domain,
                           const parallel::Communicator& comm, particles::ParticleStore& store);

// The fluid's state, global arrays summed from each rank's part (fluid_velocity, _pressure,
// _eps, _face_flux, the clock and the inflow). Collective.
void addFluidArrays(const parallel::Communicator& comm, const mesh::Mesh& mesh,
                    const fluid::FluidSolver& fluid, io::CheckpointData& data);
// The state addFluidArrays wrote; InputError when the mesh's cell count differs.
fluid::FluidSolver::State fluidStateFrom(const io::CheckpointData& data, const mesh::Mesh& mesh);

// Particle snapshots with the contact network every output.contacts_interval: the network goes
// with the first snapshot at or after each interval, so when the next one falls due is part of
// a run's state (the checkpoint attribute next_contacts_time).
class ContactNetworkCadence {
public:
    explicit ContactNetworkCadence(Real contacts_interval) : interval_(contacts_interval) {}
    // One snapshot, with the contact network when it is due. Collective.
    void write(io::ParticleWriter& writer, std::int64_t step, Real time,
               const particles::ParticleStore& store, const dem::DemSystem& dem);
    // A checkpoint's state: written into it, and taken back on a restart (a checkpoint without
    // it, of a settled bed or from before the attribute: the first interval after its time).
    void addTo(io::CheckpointData& data) const;
    void resumeFrom(const io::CheckpointData& checkpoint);

private:
    Real interval_ = 0, next_ = 0; // s
};

// Interleaved x, y, z of the first `count` vectors, and the vector at index i of such an array.
std::vector<double> flatten(const std::vector<Vec3>& values, std::size_t count);
inline Vec3 vec3At(const std::vector<double>& flat, std::size_t i) {
    return Vec3(flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]);
}

} // namespace tubebed::app
