// Collective parallel-HDF5 writer of the particle snapshots (see particle_writer.hpp).

#include "io/particle_writer.hpp"

#include "core/error.hpp"
#include "core/log.hpp"
#include "io/hdf5_support.hpp"
#include "io/xdmf.hpp"

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <numeric>
#include <optional>
#include <set>
#include <utility>
#include <vector>

namespace tubebed::io {

ParticleColumns ownedColumns(const particles::ParticleStore& store) {
    const std::size_t n = store.numOwned();
    return {
        .id = std::span(store.id).first(n),
        .species = std::span(store.species).first(n),
        .radius = std::span(store.radius).first(n),
        .position = std::span(store.position).first(n),
        .velocity = std::span(store.velocity).first(n),
        .omega = std::span(store.omega).first(n),
        .force_fluid = std::span(store.external_force).first(n),
        .force_contact = std::span(store.force).first(n),
    };
}

namespace {

// The contact list as it is stored: one compound row per contact.
struct ContactRow {
    std::int64_t id_a;
    std::int64_t id_b;
    double force;
};

hdf5::Handle contactRowType(bool native) {
    hdf5::Handle type(H5Tcreate(H5T_COMPOUND, sizeof(ContactRow)), H5Tclose);
    H5Tinsert(type.get(), "id_a", HOFFSET(ContactRow, id_a),
              native ? H5T_NATIVE_INT64 : H5T_STD_I64LE);
    H5Tinsert(type.get(), "id_b", HOFFSET(ContactRow, id_b),
              native ? H5T_NATIVE_INT64 : H5T_STD_I64LE);
    H5Tinsert(type.get(), "force", HOFFSET(ContactRow, force),
              native ? H5T_NATIVE_DOUBLE : H5T_IEEE_F64LE);
    if (!native)
        H5Tpack(type.get());
    return type;
}

} // namespace

struct ParticleWriter::State {
    State(const parallel::Communicator& communicator, std::string file_path)
        : comm(communicator), path(std::move(file_path)) {}
    parallel::Communicator comm;
    std::string path;
    hdf5::Handle file;
    hdf5::Handle transfer;
    std::vector<XdmfParticleStep> steps; // committed
    // Written but not yet linked: an unlinked group lives while its handle is open.
    struct Pending {
        hdf5::Handle group;
        std::string name;
        XdmfParticleStep step;
    };
    std::vector<Pending> pending;
    double commit_lag = XdmfSidecar::max_lag_seconds;
    std::chrono::steady_clock::time_point last_commit = std::chrono::steady_clock::now();
    std::optional<XdmfSidecar> sidecar;       // on rank 0
    std::set<std::int64_t> polyvertex_counts; // the /polyvertex/n_<count> datasets written
};

ParticleWriter::ParticleWriter(const parallel::Communicator& comm, std::string path,
                               const std::string& case_yaml)
    : state_(std::make_unique<State>(comm, std::move(path))) {
    const hdf5::SilenceErrors quiet;
    state_->file = hdf5::createParallelFile(comm, state_->path);
    state_->transfer = hdf5::collectiveTransfer(state_->path);
    hdf5::writeStringAttribute(state_->file.get(), "format", "tubebed-particles", state_->path);
    hdf5::writeInt64Attribute(state_->file.get(), "format_version", 1, state_->path);
    hdf5::writeStringAttribute(state_->file.get(), "case_yaml", case_yaml, state_->path);
    hdf5::flush(state_->file.get(), state_->path);
    if (comm.isRoot())
        state_->sidecar.emplace(xdmfPath(), "particles");
}

ParticleWriter::ParticleWriter(const parallel::Communicator& comm, std::string path,
                               const std::string& case_yaml, std::int64_t resume_after_step)
    : state_(std::make_unique<State>(comm, path)) {
    if (comm.max(std::filesystem::exists(path) ? 0 : 1) != 0) {
        state_ = ParticleWriter(comm, std::move(path), case_yaml).state_;
        return;
    }
    const hdf5::SilenceErrors quiet;
    State& s = *state_;
    s.file = hdf5::openParallelFile(comm, s.path);
    s.transfer = hdf5::collectiveTransfer(s.path);
    const auto kept = hdf5::pruneSnapshots(s.file.get(), resume_after_step, s.path);
    if (comm.isRoot())
        s.sidecar.emplace(xdmfPath(), "particles");
    for (const auto& [step, time] : kept) {
        const std::string name = hdf5::stepGroupName(step) + "/id";
        hdf5::Handle set(H5Dopen2(s.file.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
        hdf5::Handle space(H5Dget_space(set.get()), H5Sclose);
        const auto count = static_cast<std::int64_t>(H5Sget_simple_extent_npoints(space.get()));
        s.steps.push_back({step, time, count});
        s.polyvertex_counts.insert(count);
        if (s.sidecar)
            s.sidecar->add(particleGridXdmf(std::filesystem::path(s.path).filename().string(),
                                            s.steps.back()));
    }
    hdf5::flush(s.file.get(), s.path);
}

ParticleWriter::~ParticleWriter() {
    // Every rank gets here together (the end of a run, or a fault all ranks raise); a fault
    // found by one rank of several aborts instead, losing what waits for its commit.
    try {
        if (state_)
            commit();
    } catch (const std::exception& error) {
        logError() << "particles.h5: the last snapshots were not committed: " << error.what();
    }
}

void ParticleWriter::setCommitLag(double seconds) {
    state_->commit_lag = std::max(0.0, seconds);
}

void ParticleWriter::commit() {
    State& s = *state_;
    // Every rank holds the same pending snapshots, so all return here or none.
    if (s.pending.empty())
        return;
    const hdf5::SilenceErrors quiet;
    std::vector<hid_t> groups;
    std::vector<std::string> names;
    for (const State::Pending& p : s.pending) {
        groups.push_back(p.group.get());
        names.push_back(p.name);
    }
    hdf5::commitSnapshotGroups(s.file.get(), groups, names, s.path);
    for (State::Pending& p : s.pending) {
        s.steps.push_back(p.step);
        if (s.sidecar)
            s.sidecar->add(
                particleGridXdmf(std::filesystem::path(s.path).filename().string(), p.step));
    }
    s.pending.clear();
    s.last_commit = std::chrono::steady_clock::now();
}

const std::string& ParticleWriter::path() const {
    return state_->path;
}

std::string ParticleWriter::xdmfPath() const {
    return std::filesystem::path(state_->path).replace_extension(".xdmf").string();
}

void ParticleWriter::updateSidecar() {
    if (state_->sidecar)
        state_->sidecar->update();
}

std::int64_t ParticleWriter::snapshots() const {
    return static_cast<std::int64_t>(state_->steps.size() + state_->pending.size());
}

void ParticleWriter::write(std::int64_t step, double time, const particles::ParticleStore& store,
                           const ContactList* contacts) {
    ParticleColumns columns = ownedColumns(store);
    const std::size_t n = store.numOwned();
    const auto implicit = std::span(store.drag_coefficient).first(n); // columns share a length
    std::vector<Vec3> fluid_force;
    if (std::any_of(implicit.begin(), implicit.end(), [](Real beta) { return beta != 0.0; })) {
        fluid_force.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            fluid_force[i] = store.external_force[i] - implicit[i] * store.velocity[i];
        columns.force_fluid = fluid_force;
    }
    write(step, time, columns, contacts);
}

void ParticleWriter::write(std::int64_t step, double time, const ParticleColumns& columns,
                           const ContactList* contacts) {
    const std::size_t n = columns.id.size();
    TUBEBED_ASSERT(state_->pending.empty()
                       ? state_->steps.empty() || step > state_->steps.back().step
                       : step > state_->pending.back().step.step);
    const parallel::Communicator& comm = state_->comm;
    // Checked on every rank together, so that a bad rank cannot leave the others waiting in a
    // collective call.
    const bool consistent =
        columns.species.size() == n && columns.radius.size() == n && columns.position.size() == n &&
        columns.velocity.size() == n && columns.omega.size() == n &&
        columns.force_fluid.size() == n && columns.force_contact.size() == n &&
        (contacts == nullptr || contacts->pairs.size() == contacts->force.size());
    if (comm.max(consistent ? 0 : 1) != 0)
        throw InternalError("ParticleWriter::write: the columns of a rank differ in length");

    const hdf5::SilenceErrors quiet;
    const std::string& path = state_->path;
    const hid_t transfer = state_->transfer.get();

    const auto count = static_cast<std::int64_t>(n);
    const std::int64_t total = comm.sum(count);
    const auto first = static_cast<hsize_t>(comm.exclusiveScan(count));
    const auto rows = static_cast<hsize_t>(count);
    const auto all_rows = static_cast<hsize_t>(total);

    const std::string name = hdf5::stepGroupName(step);
    hdf5::Handle group = hdf5::createUnlinkedGroup(state_->file.get(), path);

    auto writeColumn = [&](const char* dataset_name, hid_t file_type, hid_t memory_type,
                           hsize_t columns_per_row, const void* data) {
        hdf5::Handle dataset = hdf5::createDataset(group.get(), dataset_name, file_type, all_rows,
                                                   columns_per_row, path);
        hdf5::writeRows(dataset.get(), memory_type, first, rows, columns_per_row, data, transfer,
                        path);
    };
    writeColumn("id", H5T_STD_I64LE, H5T_NATIVE_INT64, 0, columns.id.data());
    writeColumn("species", H5T_STD_I32LE, H5T_NATIVE_INT32, 0, columns.species.data());
    writeColumn("radius", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 0, columns.radius.data());
    writeColumn("position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, columns.position.data());
    writeColumn("velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, columns.velocity.data());
    writeColumn("omega", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, columns.omega.data());
    writeColumn("force_fluid", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, columns.force_fluid.data());
    writeColumn("force_contact", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3,
                columns.force_contact.data());

    // Every rank must agree on whether the dataset exists (creation is collective).
    const int any_contacts = comm.max(contacts != nullptr ? 1 : 0);
    if (any_contacts != 0) {
        std::vector<ContactRow> contact_rows;
        if (contacts != nullptr)
            for (std::size_t k = 0; k < contacts->pairs.size(); ++k)
                contact_rows.push_back(
                    {contacts->pairs[k][0], contacts->pairs[k][1], contacts->force[k]});
        const auto contact_count = static_cast<std::int64_t>(contact_rows.size());
        const auto contact_total = static_cast<hsize_t>(comm.sum(contact_count));
        const auto contact_first = static_cast<hsize_t>(comm.exclusiveScan(contact_count));
        const hdf5::Handle file_type = contactRowType(false);
        const hdf5::Handle memory_type = contactRowType(true);
        hdf5::Handle dataset =
            hdf5::createDataset(group.get(), "contacts", file_type.get(), contact_total, 0, path);
        // An empty network (no bead touching another or a wall) is an empty dataset: HDF5
        // refuses a collective write to a dataset of no rows.
        if (contact_total > 0)
            hdf5::writeRows(dataset.get(), memory_type.get(), contact_first,
                            static_cast<hsize_t>(contact_count), 0, contact_rows.data(), transfer,
                            path);
    }

    // The vertex cells for the sidecar, once per particle count (usually once per run).
    if (state_->polyvertex_counts.insert(total).second) {
        if (state_->polyvertex_counts.size() == 1)
            hdf5::createGroup(state_->file.get(), "polyvertex", path);
        std::vector<std::int64_t> vertices(n);
        std::iota(vertices.begin(), vertices.end(), static_cast<std::int64_t>(first));
        hdf5::Handle dataset = hdf5::createDataset(state_->file.get(), polyvertexDataset(total),
                                                   H5T_STD_I64LE, all_rows, 0, path);
        hdf5::writeRows(dataset.get(), H5T_NATIVE_INT64, first, rows, 0, vertices.data(), transfer,
                        path);
    }

    // Written last: a group with a `time` attribute is a complete snapshot.
    hdf5::writeInt64Attribute(group.get(), "step", step, path);
    hdf5::writeDoubleAttribute(group.get(), "time", time, path);
    state_->pending.push_back({std::move(group), name, {step, time, total}});

    // Bounded in count too: each pending snapshot holds an open group.
    constexpr std::size_t most_pending = 256;
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - state_->last_commit)
            .count();
    const bool due = waited >= state_->commit_lag || state_->pending.size() >= most_pending;
    if (comm.max(comm.isRoot() && due ? 1 : 0) != 0) // rank 0's clock decides for all
        commit();
}

} // namespace tubebed::io
