#include "app/run_state.hpp"

#include "core/error.hpp"
#include "core/log.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>

namespace tubebed::app {

namespace {

volatile std::sig_atomic_t stop_requested = 0;

extern "C" void requestStop(int) {
    stop_requested = 1;
}

constexpr const char* run_kind_attribute = "run_kind";

const char* runKindName(RunKind kind) {
    switch (kind) {
    case RunKind::coupled:
        return "coupled";
    case RunKind::fluid_only:
        return "fluid-only";
    case RunKind::dem_only:
        return "DEM-only";
    }
    return "?";
}

} // namespace

StopSignals::StopSignals() {
    stop_requested = 0;
    std::signal(SIGTERM, requestStop);
    std::signal(SIGUSR1, requestStop);
}

StopSignals::~StopSignals() {
    std::signal(SIGTERM, SIG_DFL);
    std::signal(SIGUSR1, SIG_DFL);
}

bool stopRequested(const parallel::Communicator& comm) {
    return comm.max(static_cast<int>(stop_requested)) != 0;
}

std::int64_t stepsBetweenCheckpoints(Real checkpoint_interval, Real time_step) {
    return checkpoint_interval > 0
               ? std::max<std::int64_t>(1, std::llround(checkpoint_interval / time_step))
               : std::int64_t{0};
}

void beginRunFolder(const config::Case& c, const parallel::Communicator& comm,
                    const std::string& run_dir, RunStartKind kind) {
    const std::filesystem::path folder(run_dir);
    bool failed = false;
    if (comm.rank() == 0) {
        std::ofstream resolved(folder / "case.yaml");
        resolved << config::resolvedYaml(c);
        failed = !resolved;
        std::vector<std::string> stale;
        if (kind != RunStartKind::continued)
            stale.push_back("checkpoint.h5");
        if (kind == RunStartKind::fresh)
            stale.push_back("settled.h5");
        for (const std::string& name : stale) {
            std::error_code error;
            if (std::filesystem::remove(folder / name, error))
                logInfo() << "removed " << (folder / name).string()
                          << " of an earlier run in this folder (this run starts afresh)";
        }
    }
    // Every rank must learn of a failure, or the others would wait forever in a collective.
    if (comm.max(failed ? 1 : 0) != 0)
        throw InputError("cannot write " + (folder / "case.yaml").string());
}

void truncateRowsAfter(const std::string& path, int time_column, Real time) {
    std::ifstream in(path);
    if (!in)
        return;
    std::string line, kept;
    bool header = true;
    while (std::getline(in, line)) {
        const char* value = line.c_str();
        for (int k = 0; k < time_column && value != nullptr; ++k) {
            value = std::strchr(value, ',');
            value = value != nullptr ? value + 1 : nullptr;
        }
        if (!header && value != nullptr && std::strtod(value, nullptr) > time * (1 + 1e-12))
            break;
        kept += line + "\n";
        header = false;
    }
    in.close();
    std::ofstream(path, std::ios::trunc) << kept;
}

void markRunKind(io::CheckpointData& data, RunKind kind) {
    data.attributes[run_kind_attribute] = static_cast<double>(kind);
}

void requireRunKind(const io::CheckpointData& data, RunKind kind, const std::string& where) {
    const auto found = data.attributes.find(run_kind_attribute);
    const auto written = found == data.attributes.end()
                             ? RunKind::coupled
                             : static_cast<RunKind>(std::lround(found->second));
    if (written != kind)
        throw InputError(where + ": a checkpoint of a " + runKindName(written) +
                         " run; this case is a " + runKindName(kind) +
                         " run (physics.fluid and physics.particles must match the run's)");
}

namespace {
constexpr const char* next_contacts_attribute = "next_contacts_time";
}

void ContactNetworkCadence::write(io::ParticleWriter& writer, std::int64_t step, Real time,
                                  const particles::ParticleStore& store,
                                  const dem::DemSystem& dem) {
    if (!(interval_ > 0 && time >= next_ - 1e-9 * interval_)) {
        writer.write(step, time, store);
        return;
    }
    std::vector<std::array<GlobalId, 2>> pairs;
    std::vector<Real> force;
    dem.contacts(pairs, force);
    const io::ContactList list{pairs, force};
    writer.write(step, time, store, &list);
    while (next_ <= time + 1e-9 * interval_)
        next_ += interval_;
}

void ContactNetworkCadence::addTo(io::CheckpointData& data) const {
    data.attributes[next_contacts_attribute] = next_;
}

void ContactNetworkCadence::resumeFrom(const io::CheckpointData& checkpoint) {
    const auto found = checkpoint.attributes.find(next_contacts_attribute);
    if (found != checkpoint.attributes.end()) {
        next_ = found->second;
        return;
    }
    const Real time = checkpoint.attribute("time", "checkpoint.h5");
    next_ = 0;
    while (interval_ > 0 && next_ <= time + 1e-9 * interval_)
        next_ += interval_;
}

std::vector<double> flatten(const std::vector<Vec3>& values, std::size_t count) {
    std::vector<double> flat(3 * count);
    for (std::size_t i = 0; i < count; ++i)
        for (int k = 0; k < 3; ++k)
            flat[3 * i + static_cast<std::size_t>(k)] = values[i][k];
    return flat;
}

void addParticleArrays(const parallel::Communicator& comm, const particles::ParticleStore& store,
                       io::CheckpointData& data) {
    const std::size_t n = store.numOwned();
    const auto cap = static_cast<std::size_t>(particles::history_capacity);
    std::vector<std::int64_t> ids(store.id.begin(),
                                  store.id.begin() + static_cast<std::ptrdiff_t>(n));
    std::vector<std::int64_t> species(store.species.begin(),
                                      store.species.begin() + static_cast<std::ptrdiff_t>(n));
    data.integers["particle_id"] = comm.allgatherv(std::span<const std::int64_t>(ids));
    data.integers["particle_species"] = comm.allgatherv(std::span<const std::int64_t>(species));
    data.integers["particle_history_partner"] =
        comm.allgatherv(std::span<const std::int64_t>(store.history_partner.data(), n * cap));
    data.reals["particle_radius"] =
        comm.allgatherv(std::span<const double>(store.radius.data(), n));
    data.reals["particle_mass"] = comm.allgatherv(std::span<const double>(store.mass.data(), n));
    data.reals["particle_inertia"] =
        comm.allgatherv(std::span<const double>(store.inertia.data(), n));
    const std::pair<const char*, const std::vector<Vec3>*> vectors[] = {
        {"particle_position", &store.position}, {"particle_velocity", &store.velocity},
        {"particle_omega", &store.omega},       {"particle_force", &store.force},
        {"particle_torque", &store.torque},     {"particle_external_force", &store.external_force}};
    for (const auto& [name, column] : vectors)
        data.reals[name] = comm.allgatherv(std::span<const double>(flatten(*column, n)));
    data.reals["particle_drag_coefficient"] =
        comm.allgatherv(std::span<const double>(store.drag_coefficient.data(), n));
    data.reals["particle_history_displacement"] =
        comm.allgatherv(std::span<const double>(flatten(store.history_displacement, n * cap)));
    data.attributes["particles"] = static_cast<double>(data.integers["particle_id"].size());
}

void restoreParticleArrays(const io::CheckpointData& data, const Domain& domain,
                           const parallel::Communicator& comm, particles::ParticleStore& store) {
    const std::string where = "checkpoint.h5";
    const auto& ids = data.integer("particle_id", where);
    const auto& species = data.integer("particle_species", where);
    const auto& partners = data.integer("particle_history_partner", where);
    const auto& radius = data.real("particle_radius", where);
    const auto& mass = data.real("particle_mass", where);
    const auto& inertia = data.real("particle_inertia", where);
    const auto& position = data.real("particle_position", where);
    const auto& velocity = data.real("particle_velocity", where);
    const auto& omega = data.real("particle_omega", where);
    const auto& force = data.real("particle_force", where);
    const auto& torque = data.real("particle_torque", where);
    const auto& external = data.real("particle_external_force", where);
    const auto& displacement = data.real("particle_history_displacement", where);
    // Checkpoints written before the semi-implicit drag existed hold no β: the drag was explicit.
    const auto drag_found = data.reals.find("particle_drag_coefficient");
    const std::vector<double>* drag =
        drag_found == data.reals.end() ? nullptr : &drag_found->second;
    const auto cap = static_cast<std::size_t>(particles::history_capacity);
    if (store.size() != 0)
        throw InternalError("restart: the particle store must start empty");
    for (std::size_t p = 0; p < ids.size(); ++p) {
        const Vec3 x = vec3At(position, p);
        if (domain.ownerOf(x) != comm.rank())
            continue;
        particles::NewParticle particle;
        particle.id = ids[p];
        particle.species = static_cast<std::int32_t>(species[p]);
        particle.radius = radius[p];
        particle.mass = mass[p];
        particle.inertia = inertia[p];
        particle.position = x;
        particle.velocity = vec3At(velocity, p);
        particle.omega = vec3At(omega, p);
        const auto i = static_cast<std::size_t>(store.addOwned(particle));
        store.force[i] = vec3At(force, p);
        store.torque[i] = vec3At(torque, p);
        store.external_force[i] = vec3At(external, p);
        store.drag_coefficient[i] = drag != nullptr ? (*drag)[p] : 0.0;
        for (std::size_t k = 0; k < cap; ++k) {
            store.history_partner[i * cap + k] = partners[p * cap + k];
            store.history_displacement[i * cap + k] = vec3At(displacement, p * cap + k);
        }
    }
    const std::int64_t restored = comm.sum(static_cast<std::int64_t>(store.numOwned()));
    if (restored != static_cast<std::int64_t>(ids.size()))
        throw InputError(where + ": " +
                         std::to_string(ids.size() - static_cast<std::size_t>(restored)) +
                         " of its " + std::to_string(ids.size()) +
                         " particles lie outside this case's tube (a different mesh?)");
    logInfo() << "restart: " << restored << " particles from the checkpoint";
}

void addFluidArrays(const parallel::Communicator& comm, const mesh::Mesh& mesh,
                    const fluid::FluidSolver& fluid, io::CheckpointData& data) {
    // Zero-filled global arrays, each entry written by one rank, summed.
    const auto cells = static_cast<std::size_t>(mesh.numCells());
    fluid::FluidSolver::State state;
    state.velocity.assign(cells, Vec3::Zero());
    state.pressure.assign(cells, 0.0);
    state.eps.assign(cells, 0.0);
    state.face_flux.assign(static_cast<std::size_t>(mesh.numFaces()), 0.0);
    fluid.exportState(state);
    std::vector<double> velocity = flatten(state.velocity, cells);
    for (std::vector<double>* values : {&velocity, &state.pressure, &state.eps, &state.face_flux})
        comm.sumInPlace(std::span<double>(*values));
    data.reals["fluid_velocity"] = std::move(velocity);
    data.reals["fluid_pressure"] = std::move(state.pressure);
    data.reals["fluid_eps"] = std::move(state.eps);
    data.reals["fluid_face_flux"] = std::move(state.face_flux);
    data.attributes["time"] = state.time;
    data.attributes["step"] = static_cast<double>(state.step);
    data.attributes["inlet_velocity"] = state.inlet_velocity;
    data.attributes["cells"] = static_cast<double>(cells);
}

fluid::FluidSolver::State fluidStateFrom(const io::CheckpointData& data, const mesh::Mesh& mesh) {
    const std::string where = "checkpoint.h5";
    const auto cells = static_cast<std::size_t>(mesh.numCells());
    if (static_cast<std::size_t>(data.attribute("cells", where)) != cells)
        throw InputError(where + ": the checkpoint has " +
                         std::to_string(static_cast<long long>(data.attribute("cells", where))) +
                         " cells, the case's mesh " + std::to_string(cells));
    fluid::FluidSolver::State state;
    const auto& velocity = data.real("fluid_velocity", where);
    state.velocity.resize(cells);
    for (std::size_t c = 0; c < cells; ++c)
        state.velocity[c] = vec3At(velocity, c);
    state.pressure = data.real("fluid_pressure", where);
    state.eps = data.real("fluid_eps", where);
    state.face_flux = data.real("fluid_face_flux", where);
    state.time = data.attribute("time", where);
    state.step = std::lround(data.attribute("step", where));
    state.inlet_velocity = data.attribute("inlet_velocity", where);
    return state;
}

} // namespace tubebed::app
