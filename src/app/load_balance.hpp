#pragma once
// Measured load balance of a coupled slab run (parallel.balance: measured). The cost of a rank
// is modelled as c_cell · (its fluid cells) + c_particle · (its particles), the two rates
// measured from the run's own phase timers; at each check the slab cuts that would equalise
// the modelled cost are computed from the particles' layer histogram, and when the busiest
// rank's predicted cost exceeds the mean by parallel.rebalance_threshold (and the new cuts
// would relieve it by 5 % or more), the run is rebalanced: the loop's whole state is taken as
// for a checkpoint, and the domain (halo plans, PETSc matrices) and the loop are rebuilt on
// the new partition from it, as a restart would. Only at those events, never per step.
// The model only proposes: the wall time per step after an event is compared with that before
// it, and cuts that did not make the run faster are reverted (and no new ones are tried for a
// few checks), so the balance is never worse than the cuts it started from beyond the noise of
// one window.

#include "app/coupled_run.hpp"
#include "app/domain.hpp"
#include "config/case.hpp"
#include "parallel/communicator.hpp"
#include "parallel/partition.hpp"
#include "particles/store.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tubebed::app {

// Whether the case asks for the measured balance; throws InputError on a bad parallel.balance
// or one that needs a slab partition it does not have.
bool measuredBalance(const config::Case& simulation_case);

// The owned particles per axial layer of the mesh (by their centres' z; beyond the ends, the end
// layers), summed over all ranks. Collective.
std::vector<double> particlesPerLayer(const parallel::Communicator& comm, const mesh::Mesh& mesh,
                                      const particles::ParticleStore& store);
// A slab partition's layer ranges, "[0,50) [50,100)".
std::string describeCuts(const parallel::Partition& partition, int cells_per_layer);

class LoadBalancer {
public:
    // `initial` must outlive the balancer (the first loop is built on it). Inactive unless the
    // case asks for parallel.balance: measured on a slab partition of several ranks.
    LoadBalancer(const config::Case& simulation_case, const parallel::Communicator& comm,
                 const Domain& initial);

    bool active() const { return active_; }
    // The domain the current loop runs on.
    const Domain& domain() const { return current_ ? *current_ : *initial_; }

    // After every fluid step: at a check, measures the cost since the last one and rebalances
    // when it pays (rebuilding `loop` on the new domain, the store refilled from its state), or
    // reverts a rebalance that did not. Collective. Returns true when it rebuilt the loop.
    bool afterStep(std::unique_ptr<CoupledLoop>& loop, particles::ParticleStore& store);

    int events() const { return events_; }

private:
    struct Sample {
        double cell_seconds = 0;     // this rank: fluid step and the coupling's cell derivatives
        double particle_seconds = 0; // this rank: DEM, void fraction, forces
    };
    static Sample timerSample();
    void startWindow();
    void rebuild(std::unique_ptr<CoupledLoop>& loop, particles::ParticleStore& store,
                 parallel::Partition partition);

    const config::Case& case_;
    parallel::Communicator comm_;
    const Domain* initial_;
    std::unique_ptr<Domain> current_;
    bool active_ = false;
    std::int64_t check_every_ = 0;
    std::int64_t steps_ = 0;        // since the window's start
    std::int64_t window_start_ = 0; // steps of warm-up left before the window opens
    Sample window_;
    double window_wall_ = 0; // wall clock at the window's start
    int events_ = 0;
    // A trial: the cuts before the last event, and the wall time per step measured with them.
    bool on_trial_ = false;
    parallel::Partition before_trial_;
    double before_trial_step_wall_ = 0;
    int hold_checks_ = 0; // checks without proposals after a revert
};

} // namespace tubebed::app
