#pragma once
// Particle storage: struct-of-arrays with named columns, owned particles first, then ghosts
// (copies of other ranks' particles near this rank's cells). The contact history lives in the
// store, keyed by the partner's global id, in a fixed number of slots per particle so that it
// can be packed and migrated like any other column. No MPI here: src/parallel moves the
// columns named in the lists below.

#include "core/types.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace tubebed::particles {

// A sphere in this bed touches at most 12 spheres and 3 walls (tube, distributor, lid).
inline constexpr int history_capacity = 16;
// Empty history slot. Walls use small negative ids (-1, -2, ...), so the sentinel is far away.
inline constexpr GlobalId no_partner = std::numeric_limits<GlobalId>::min();

// Every column of the store, by name, for the pack/unpack code in src/parallel.
enum class Column {
    id,
    species,
    radius,
    mass,
    inertia,
    position,
    velocity,
    omega,
    force,
    torque,
    external_force,
    drag_coefficient,
    history_partner,
    history_displacement,
};

// A particle that changes owner takes everything with it, contact history included.
inline constexpr std::array migrating_columns = {
    Column::id,
    Column::species,
    Column::radius,
    Column::mass,
    Column::inertia,
    Column::position,
    Column::velocity,
    Column::omega,
    Column::force,
    Column::torque,
    Column::external_force,
    Column::drag_coefficient,
    Column::history_partner,
    Column::history_displacement,
};

// What another rank needs to compute contacts with a copy of the particle.
inline constexpr std::array ghost_columns = {
    Column::id,       Column::species,  Column::radius, Column::mass,
    Column::position, Column::velocity, Column::omega,
};

// Refreshed on the ghosts every DEM sub-step (the rest of the ghost columns do not change).
inline constexpr std::array ghost_refresh_columns = {Column::position, Column::velocity,
                                                     Column::omega};

// Summed from the ghosts back into their owners (Newton's third law across ranks).
inline constexpr std::array ghost_reverse_columns = {Column::force, Column::torque};

// Raw view of one column: particle i occupies bytes [i*bytes_per_particle, (i+1)*...).
struct ColumnBytes {
    std::byte* data;
    std::size_t bytes_per_particle;
};
struct ConstColumnBytes {
    const std::byte* data;
    std::size_t bytes_per_particle;
};

// The state given when a particle is created; the accumulators start at zero.
struct NewParticle {
    GlobalId id = 0;
    std::int32_t species = 1;
    Real radius = 0;
    Real mass = 0;
    Real inertia = 0;
    Vec3 position = Vec3::Zero();
    Vec3 velocity = Vec3::Zero();
    Vec3 omega = Vec3::Zero();
};

class ParticleStore {
public:
    std::vector<GlobalId> id;
    std::vector<std::int32_t> species; // 1-based, as in the case file
    std::vector<Real> radius;
    std::vector<Real> mass;
    std::vector<Real> inertia;
    std::vector<Vec3> position;
    std::vector<Vec3> velocity;
    std::vector<Vec3> omega;
    std::vector<Vec3> force;
    std::vector<Vec3> torque;
    std::vector<Vec3> external_force;
    // β of a semi-implicit drag, kg/s: the integrator adds −β v implicitly (external_force then
    // holds β u_f); 0 when the drag is explicit, inside external_force.
    std::vector<Real> drag_coefficient;
    // history_capacity slots per particle: slot s of particle i is at i*history_capacity + s.
    std::vector<GlobalId> history_partner;
    std::vector<Vec3> history_displacement;

    std::size_t numOwned() const { return num_owned_; }
    std::size_t numGhosts() const { return size() - num_owned_; }
    std::size_t size() const { return id.size(); }
    bool isGhost(std::size_t i) const { return i >= num_owned_; }

    // Appends an owned particle and returns its index. Only while there are no ghosts (adding
    // owned particles would shift the ghosts and invalidate the ghost plan).
    LocalIndex addOwned(const NewParticle& particle);

    // Appends `count` owned particles with zeroed columns and empty history (for unpacking);
    // returns the index of the first. Only while there are no ghosts.
    LocalIndex growOwned(std::size_t count);

    // Keeps the owned particles with keep[i] != 0, in their order. Only while there are no ghosts.
    void compactOwned(std::span<const std::uint8_t> keep);

    // Reorders the owned particles: the particle at new index k is the one at old_index[k].
    // old_index must be a permutation of 0..numOwned()-1. Only while there are no ghosts.
    void permuteOwned(std::span<const LocalIndex> old_index);

    // Exchanges every column of particles a and b (both owned or both ghosts).
    void swapParticles(std::size_t a, std::size_t b);

    void clearGhosts() { resizeAll(num_owned_); }
    // Sets the number of ghosts; new ghosts are zeroed with empty history.
    void resizeGhosts(std::size_t num_ghosts) { resizeAll(num_owned_ + num_ghosts); }

    // Contact history. findHistory returns the slot holding `partner`, or -1.
    int findHistory(std::size_t particle, GlobalId partner) const;
    // Slot for `partner`, inserted (with zero displacement) if absent; throws Fault with the
    // particle id when all slots are taken.
    int insertHistory(std::size_t particle, GlobalId partner);
    // Frees the partner's slot; returns whether it was there.
    bool eraseHistory(std::size_t particle, GlobalId partner);
    int historyCount(std::size_t particle) const;
    Vec3& historyDisplacement(std::size_t particle, int slot) {
        return history_displacement[particle * history_capacity + static_cast<std::size_t>(slot)];
    }
    const Vec3& historyDisplacement(std::size_t particle, int slot) const {
        return history_displacement[particle * history_capacity + static_cast<std::size_t>(slot)];
    }

    ColumnBytes columnBytes(Column column);
    ConstColumnBytes columnBytes(Column column) const;

private:
    void resizeAll(std::size_t n);
    void requireNoGhosts(const char* operation) const;

    std::size_t num_owned_ = 0;
};

// Bytes one particle takes in the given columns (the unit of pack buffers).
std::size_t bytesPerParticle(std::span<const Column> columns);

const char* columnName(Column column);

} // namespace tubebed::particles
