#pragma once
// particles.h5: one group /step_NNNNNNNN per snapshot (attribute `time`, s) holding the owned
// particles of every rank as rows of the datasets id, species, radius, position, velocity,
// omega, force_fluid, force_contact, and optionally the contact list `contacts`. Rows are
// written collectively with parallel HDF5, each rank's block placed by an exclusive scan of the
// per-rank counts, so their order follows the ranks (readers sort by id). Snapshots are
// committed (flushed, linked under their names, flushed again) in batches: at the first snapshot
// written 2 s of wall time or more after the last commit, before every checkpoint (commit()) and
// at the end. A flush syncs the file to disk, 19 of the 25 ms a snapshot took on 2 ranks when
// each was committed alone. A killed run leaves a file readable up to the last commit; the XDMF
// sidecar (particles.xdmf next to it) lists committed snapshots only and is rewritten
// atomically after them (once large, at most 2 s of wall time behind: xdmf.hpp).
// The resolved case file is stored as the file attribute `case_yaml`. Layout: docs/output.md.

#include "core/types.hpp"
#include "parallel/communicator.hpp"
#include "particles/store.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

namespace tubebed::io {

// The columns of one snapshot of this rank's particles (all spans of the same length).
struct ParticleColumns {
    std::span<const GlobalId> id;
    std::span<const std::int32_t> species;
    std::span<const Real> radius;
    std::span<const Vec3> position;
    std::span<const Vec3> velocity;
    std::span<const Vec3> omega;
    std::span<const Vec3> force_fluid;
    std::span<const Vec3> force_contact;
};

// The owned particles of a store: force_fluid is store.external_force (the fluid force held over
// the DEM sub-steps) and force_contact is store.force (the DEM's own sum: contacts and body
// forces), each as last computed. A semi-implicit drag's −β v is not in external_force;
// ParticleWriter::write of a store adds it back.
ParticleColumns ownedColumns(const particles::ParticleStore& store);

// The contacts this rank reports (each contact once over all ranks): the two particle ids (a
// wall is a negative id) and the magnitude of the contact force, N.
struct ContactList {
    std::span<const std::array<GlobalId, 2>> pairs;
    std::span<const Real> force;
};

class ParticleWriter {
public:
    // Collective. Creates (truncates) `path`, stores `case_yaml` as an attribute, and writes
    // the sidecar next to it (same name, extension .xdmf). Throws InputError if the file cannot
    // be created.
    ParticleWriter(const parallel::Communicator& comm, std::string path,
                   const std::string& case_yaml);
    // A restarted run: opens the existing file and keeps its complete snapshots up to
    // resume_after_step (the checkpoint's), dropping later ones; creates it if it is missing.
    ParticleWriter(const parallel::Communicator& comm, std::string path,
                   const std::string& case_yaml, std::int64_t resume_after_step);
    ~ParticleWriter();
    ParticleWriter(const ParticleWriter&) = delete;
    ParticleWriter& operator=(const ParticleWriter&) = delete;

    // Collective: one snapshot, group step_<step>, committed with the others pending once the
    // last commit lies the commit lag or more behind (on rank 0's clock). Steps must increase from
    // call to call. Throws InternalError if the spans of a rank disagree in length, Fault if
    // writing fails.
    void write(std::int64_t step, double time, const ParticleColumns& columns,
               const ContactList* contacts = nullptr);
    // The owned particles of a store, force_fluid the fluid's whole force on each (a
    // semi-implicit drag's −β v, which the integrator adds, included at the current v).
    void write(std::int64_t step, double time, const particles::ParticleStore& store,
               const ContactList* contacts = nullptr);

    // Collective: links the pending snapshots into the file and flushes it (before a checkpoint,
    // so that a restart finds every snapshot up to it). The destructor does it too.
    void commit();
    // Wall seconds a written snapshot may wait for its commit (default 2); 0 commits each one
    // at once.
    void setCommitLag(double seconds);

    const std::string& path() const;
    std::string xdmfPath() const;
    // Not collective: brings the sidecar up to date now (it may lag by up to 2 s of wall time
    // once it is large; see xdmf.hpp). Also done by the destructor. Call before a checkpoint.
    void updateSidecar();
    std::int64_t snapshots() const; // written, committed or pending

private:
    struct State;
    std::unique_ptr<State> state_;
};

} // namespace tubebed::io
