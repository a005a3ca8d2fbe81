#pragma once
// The Simulation object: builds the modules from the case and owns the time loop. It is the one
// place that decides when to communicate (STYLE.md b1); the modules it drives never call MPI.
//
// DEM-only scenes (physics.fluid: false) run here: insertion, the DEM with migration and ghosts
// across ranks, particles.h5 snapshots with contact networks, monitor.csv, progress, checkpoints
// and restarts; fluid-only and coupled scenes run in coupled_run.

#include "app/domain.hpp"
#include "config/case.hpp"
#include "core/timer.hpp"
#include "dem/dem_system.hpp"
#include "dem/settings.hpp"
#include "parallel/communicator.hpp"
#include "parallel/ghosts.hpp"
#include "particles/store.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace tubebed::app {

// The DEM settings a case asks for (the walls are the mesh's tube).
dem::DemSettings demSettingsFor(const config::Case& simulation_case, Real tube_radius,
                                Real tube_length);
// The same without the insertion: the species, walls and contact law, all the step check needs.
dem::DemSettings contactSettingsFor(const config::Case& simulation_case);

// The case with `time.dem_dt: auto` replaced by the longest step that divides time.fluid_dt
// into whole sub-steps and passes the start-up check; other cases come back unchanged. `how`
// (optional) receives a line saying what was chosen (empty when nothing was automatic).
config::Case withDemStepResolved(config::Case simulation_case, std::string* how = nullptr);

// Hands every owned particle to the rank owning its cell; a particle outside the tube is a fault.
// Collective.
void migrateToOwners(const Domain& domain, const parallel::Communicator& comm,
                     particles::ParticleStore& store);

// The DEM's rebuild check for one sub-step, after beginStep(): whether any rank's particle may
// cross half the skin, with an allreduce only when the schedule says a check is due (made
// every sub-step, it cost more than the check). Collective when it communicates.
bool demRebuildDue(dem::RebuildSchedule& schedule, const dem::DemSystem& dem,
                   const parallel::Communicator& comm);

// A sub-step without a rebuild: the ghosts' refresh started, the forces that read no ghost
// computed meanwhile (dem.computeOwnedForces()), the refresh finished; dem.finishStep() does the
// rest. The message's latency is then hidden behind that work. Collective over the neighbours.
void refreshGhostsWithOwnedForces(parallel::GhostPlan& ghosts, dem::DemSystem& dem,
                                  particles::ParticleStore& store);

// How often output falls due, in whole time steps (decided once, so the loop only compares
// integers): a snapshot at step 0, every `every` steps and at the last step. An interval that
// is not a whole multiple of the step is rounded to the nearest one (at least one step).
struct OutputCadence {
    std::int64_t every = 1;
    std::int64_t total_steps = 0;
    bool due(std::int64_t step) const { return step % every == 0 || step == total_steps; }
};
OutputCadence outputCadence(Real interval, Real time_step, std::int64_t total_steps);

class Simulation {
public:
    // restart_dir non-empty: continue that run from its checkpoint.h5 (any kind of run);
    // from_dir non-empty: start the flow stage from that run's settled bed (settled.h5).
    Simulation(config::Case simulation_case, const parallel::Communicator& comm,
               std::string run_dir, std::string restart_dir = "", std::string from_dir = "");
    // A line for the run's log, written once log.txt is open (choices made before the run).
    void addStartNote(std::string line) { start_notes_.push_back(std::move(line)); }
    // Returns false when the run stopped on request (SIGTERM/SIGUSR1) before time.end.
    bool run();

private:
    void prepareRunDir();
    bool runDem(const Domain& domain, const RunStart& run_start);

    config::Case case_;
    const parallel::Communicator& comm_;
    std::string run_dir_;
    std::string restart_dir_;
    std::string from_dir_;
    std::vector<std::string> start_notes_;
    particles::ParticleStore particles_;
};

} // namespace tubebed::app
