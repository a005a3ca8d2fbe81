#include "app/load_balance.hpp"

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/timer.hpp"
#include "parallel/partition.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace tubebed::app {

namespace {

// The first steps after a (re)build pay the pressure preconditioner's set-up and the first
// neighbour lists: they are left out of the measurement.
constexpr std::int64_t warmup_steps = 5;
// The first check comes this many measured steps after the start (an equal-cell start can be
// far off when the bed fills one slab), later ones every parallel.rebalance_interval.
constexpr std::int64_t first_check_steps = 20;
// New cuts must relieve the busiest rank by at least this much to pay for a rebuild.
constexpr double least_gain = 0.05;

std::vector<double> perRankCost(const parallel::Partition& partition, int cells_per_layer,
                                const std::vector<double>& layer_cost) {
    std::vector<double> cost(static_cast<std::size_t>(partition.num_parts), 0.0);
    for (int part = 0; part < partition.num_parts; ++part) {
        const parallel::LayerRange range = parallel::slabLayers(partition, cells_per_layer, part);
        for (int layer = range.first; layer < range.last; ++layer)
            cost[static_cast<std::size_t>(part)] += layer_cost[static_cast<std::size_t>(layer)];
    }
    return cost;
}

} // namespace

std::string describeCuts(const parallel::Partition& partition, int cells_per_layer) {
    std::ostringstream out;
    for (int part = 0; part < partition.num_parts; ++part) {
        const parallel::LayerRange range = parallel::slabLayers(partition, cells_per_layer, part);
        out << (part > 0 ? " " : "") << "[" << range.first << "," << range.last << ")";
    }
    return out.str();
}

std::vector<double> particlesPerLayer(const parallel::Communicator& comm, const mesh::Mesh& mesh,
                                      const particles::ParticleStore& store) {
    const std::vector<Real>& z = mesh.layerZ();
    const auto num_layers = static_cast<std::size_t>(mesh.numLayers());
    std::vector<double> histogram(num_layers, 0.0);
    for (std::size_t i = 0; i < store.numOwned(); ++i) {
        const auto above = std::upper_bound(z.begin(), z.end(), store.position[i].z());
        const auto layer = std::clamp<std::ptrdiff_t>(above - z.begin() - 1, 0,
                                                      static_cast<std::ptrdiff_t>(num_layers) - 1);
        histogram[static_cast<std::size_t>(layer)] += 1;
    }
    comm.sumInPlace(std::span<double>(histogram));
    return histogram;
}

bool measuredBalance(const config::Case& simulation_case) {
    if (simulation_case.parallel.balance != "cells" &&
        simulation_case.parallel.balance != "measured")
        throw InputError(simulation_case.source_path + ": parallel.balance = '" +
                         simulation_case.parallel.balance + "' (valid: cells, measured)");
    const bool measured = simulation_case.parallel.balance == "measured";
    if (measured && simulation_case.parallel.partitioner != config::Partitioner::slab)
        throw InputError(
            simulation_case.source_path +
            ": parallel.balance = 'measured' moves slab cuts; it needs "
            "parallel.partitioner = 'slab' (not '" +
            std::string(config::partitionerName(simulation_case.parallel.partitioner)) + "')");
    return measured;
}

LoadBalancer::LoadBalancer(const config::Case& simulation_case, const parallel::Communicator& comm,
                           const Domain& initial)
    : case_(simulation_case), comm_(comm), initial_(&initial) {
    const bool measured = measuredBalance(simulation_case);
    active_ = measured && comm.size() > 1;
    check_every_ =
        std::max<std::int64_t>(1, std::llround(simulation_case.parallel.rebalance_interval /
                                               simulation_case.time.fluid_dt));
    startWindow();
}

LoadBalancer::Sample LoadBalancer::timerSample() {
    const TimerRegistry& t = timers();
    Sample s;
    const double derivatives = t.seconds("coupling.fluid_derivatives");
    s.cell_seconds = t.seconds("fluid.step") + derivatives;
    s.particle_seconds = t.seconds("dem.step") + t.seconds("dem.ghosts") +
                         t.seconds("dem.migrate") + t.seconds("coupling.void_fraction") +
                         t.seconds("coupling.forces") - derivatives;
    return s;
}

void LoadBalancer::startWindow() {
    steps_ = 0;
    window_start_ = warmup_steps;
}

void LoadBalancer::rebuild(std::unique_ptr<CoupledLoop>& loop, particles::ParticleStore& store,
                           parallel::Partition partition) {
    ScopedTimer timer("balance.rebuild");
    const io::CheckpointData state = loop->checkpointData();
    auto next =
        std::make_unique<Domain>(repartitionedDomain(domain(), case_, comm_, std::move(partition)));
    loop.reset(); // before its domain goes
    store = particles::ParticleStore();
    current_ = std::move(next);
    loop = std::make_unique<CoupledLoop>(case_, *current_, comm_, store, &state);
    startWindow();
}

bool LoadBalancer::afterStep(std::unique_ptr<CoupledLoop>& loop, particles::ParticleStore& store) {
    if (!active_)
        return false;
    if (window_start_ > 0) {
        if (--window_start_ == 0) {
            window_ = timerSample();
            window_wall_ = comm_.max(wallSeconds());
        }
        return false;
    }
    ++steps_;
    // The first window (and a trial's) is short: an equal-cell start can be far off, and a
    // trial should be judged soon; later ones every parallel.rebalance_interval.
    const std::int64_t due =
        events_ == 0 || on_trial_ ? std::min(first_check_steps, check_every_) : check_every_;
    if (steps_ % due != 0)
        return false;

    // Rates from the busiest rank of each kind: the others' timers include waiting for it.
    const Sample now = timerSample();
    const double wall_now = comm_.max(wallSeconds());
    const auto window_steps = static_cast<double>(steps_);
    const double step_wall = (wall_now - window_wall_) / window_steps;
    const Domain& domain = this->domain();
    const int cells_per_layer = static_cast<int>(domain.mesh.cellsPerLayer());
    const int layers = domain.mesh.numLayers();
    const auto owned_cells = static_cast<double>(
        std::count(domain.partition.owner.begin(), domain.partition.owner.end(), comm_.rank()));
    const double cell_seconds = comm_.max(now.cell_seconds - window_.cell_seconds);
    const double particle_seconds = comm_.max(now.particle_seconds - window_.particle_seconds);
    const double max_cells = comm_.max(owned_cells);
    const double max_particles = comm_.max(static_cast<double>(store.numOwned()));
    // Per step, so that the log reads as the cost of one fluid step (the cuts need only the ratio).
    const double per_cell = max_cells > 0 ? cell_seconds / max_cells / window_steps : 0.0;
    const double per_particle =
        max_particles > 0 ? particle_seconds / max_particles / window_steps : 0.0;
    window_ = now;
    window_wall_ = wall_now;
    steps_ = 0;
    std::ostringstream line;
    line.precision(3);
    line << "balance at t = " << loop->time() << " s: " << step_wall * 1e3
         << " ms per fluid step over the last " << window_steps << " steps on slabs "
         << describeCuts(domain.partition, cells_per_layer);

    if (on_trial_) {
        on_trial_ = false;
        // Within a percent the two are the machine's noise: keep the new cuts only if faster.
        constexpr double noise = 0.01;
        if (step_wall > (1 - noise) * before_trial_step_wall_) {
            line << ", against " << before_trial_step_wall_ * 1e3 << " ms before: reverted to "
                 << describeCuts(before_trial_, cells_per_layer);
            const double start = wallSeconds();
            rebuild(loop, store, std::move(before_trial_));
            ++events_;
            hold_checks_ = 4;
            logInfo() << line.str() << " (" << wallSeconds() - start << " s)";
            return true;
        }
        logInfo() << line.str() << ", against " << before_trial_step_wall_ * 1e3
                  << " ms before: kept";
        return false;
    }
    if (hold_checks_ > 0) {
        --hold_checks_;
        logInfo() << line.str() << " (no new cuts for " << hold_checks_ + 1
                  << " more checks after a revert)";
        return false;
    }

    const auto num_layers = static_cast<std::size_t>(layers);
    const std::vector<double> histogram = particlesPerLayer(comm_, domain.mesh, store);
    std::vector<double> layer_cost(num_layers);
    for (std::size_t l = 0; l < num_layers; ++l)
        layer_cost[l] = cells_per_layer * per_cell + histogram[l] * per_particle;

    const std::vector<double> cost_now = perRankCost(domain.partition, cells_per_layer, layer_cost);
    parallel::Partition proposal =
        parallel::partitionSlabs(layers, cells_per_layer, layer_cost, comm_.size());
    const std::vector<double> cost_new = perRankCost(proposal, cells_per_layer, layer_cost);
    double total = 0;
    for (double c : cost_now)
        total += c;
    const double mean = total / static_cast<double>(cost_now.size());
    const double busiest_now = *std::max_element(cost_now.begin(), cost_now.end());
    const double busiest_new = *std::max_element(cost_new.begin(), cost_new.end());
    const double imbalance = mean > 0 ? busiest_now / mean : 1.0;
    const bool rebalance = imbalance > case_.parallel.rebalance_threshold &&
                           busiest_new < (1 - least_gain) * busiest_now;
    line << "; model: " << per_cell * 1e6 << " us per cell, " << per_particle * 1e6
         << " us per particle, predicted imbalance " << imbalance;
    if (!rebalance) {
        logInfo() << line.str() << " (kept)";
        return false;
    }
    line << ", new slabs " << describeCuts(proposal, cells_per_layer) << " predicted "
         << (mean > 0 ? busiest_new / mean : 1.0);
    const double start = wallSeconds();
    before_trial_ = domain.partition;
    before_trial_step_wall_ = step_wall;
    rebuild(loop, store, std::move(proposal));
    on_trial_ = true;
    ++events_;
    logInfo() << line.str() << ": rebalanced on trial (event " << events_ << ", "
              << wallSeconds() - start << " s)";
    return true;
}

} // namespace tubebed::app
