// Particle store: column bookkeeping and the contact-history slots.
#include "particles/store.hpp"

#include "core/error.hpp"

#include <string>
#include <type_traits>
#include <utility>

namespace tubebed::particles {

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(Real), "Vec3 columns are packed as 3 doubles");

// Calls f(column_vector, slots_per_particle) for every column, so that resizing, swapping and
// permuting cannot forget one.
template <typename Store, typename F>
void forEachColumn(Store& s, F&& f) {
    f(s.id, 1);
    f(s.species, 1);
    f(s.radius, 1);
    f(s.mass, 1);
    f(s.inertia, 1);
    f(s.position, 1);
    f(s.velocity, 1);
    f(s.omega, 1);
    f(s.force, 1);
    f(s.torque, 1);
    f(s.external_force, 1);
    f(s.drag_coefficient, 1);
    f(s.history_partner, history_capacity);
    f(s.history_displacement, history_capacity);
}

template <typename T>
T zeroOf() {
    if constexpr (std::is_same_v<T, Vec3>)
        return Vec3::Zero();
    else
        return T{0};
}

template <typename Vector>
ColumnBytes bytesOf(Vector& column, std::size_t slots) {
    using T = typename Vector::value_type;
    return {reinterpret_cast<std::byte*>(column.data()), sizeof(T) * slots};
}

} // namespace

void ParticleStore::requireNoGhosts(const char* operation) const {
    if (numGhosts() != 0)
        throw InternalError(std::string("ParticleStore::") + operation +
                            " called while ghosts are present (clear them first)");
}

void ParticleStore::resizeAll(std::size_t n) {
    forEachColumn(*this, [n](auto& column, int slots) {
        using T = typename std::remove_reference_t<decltype(column)>::value_type;
        T fill = zeroOf<T>();
        if constexpr (std::is_same_v<T, GlobalId>) {
            if (slots == history_capacity)
                fill = no_partner;
        }
        column.resize(n * static_cast<std::size_t>(slots), fill);
    });
    if (num_owned_ > n)
        num_owned_ = n;
}

LocalIndex ParticleStore::addOwned(const NewParticle& particle) {
    const LocalIndex index = growOwned(1);
    const auto i = static_cast<std::size_t>(index);
    id[i] = particle.id;
    species[i] = particle.species;
    radius[i] = particle.radius;
    mass[i] = particle.mass;
    inertia[i] = particle.inertia;
    position[i] = particle.position;
    velocity[i] = particle.velocity;
    omega[i] = particle.omega;
    return index;
}

LocalIndex ParticleStore::growOwned(std::size_t count) {
    requireNoGhosts("growOwned");
    const std::size_t first = num_owned_;
    resizeAll(first + count);
    num_owned_ = first + count;
    return static_cast<LocalIndex>(first);
}

void ParticleStore::compactOwned(std::span<const std::uint8_t> keep) {
    requireNoGhosts("compactOwned");
    TUBEBED_ASSERT(keep.size() == num_owned_);
    std::size_t kept = 0;
    for (std::size_t i = 0; i < num_owned_; ++i) {
        if (!keep[i])
            continue;
        if (kept != i) {
            forEachColumn(*this, [i, kept](auto& column, int slots) {
                const auto w = static_cast<std::size_t>(slots);
                for (std::size_t s = 0; s < w; ++s)
                    column[kept * w + s] = column[i * w + s];
            });
        }
        ++kept;
    }
    num_owned_ = kept;
    resizeAll(kept);
}

void ParticleStore::permuteOwned(std::span<const LocalIndex> old_index) {
    requireNoGhosts("permuteOwned");
    TUBEBED_ASSERT(old_index.size() == num_owned_);
    std::vector<std::uint8_t> seen(num_owned_, 0);
    for (LocalIndex k : old_index) {
        TUBEBED_ASSERT(k >= 0 && static_cast<std::size_t>(k) < num_owned_ && !seen[k]);
        seen[static_cast<std::size_t>(k)] = 1;
    }
    forEachColumn(*this, [&](auto& column, int slots) {
        const auto w = static_cast<std::size_t>(slots);
        std::remove_reference_t<decltype(column)> permuted(column.size());
        for (std::size_t k = 0; k < num_owned_; ++k) {
            const auto from = static_cast<std::size_t>(old_index[k]);
            for (std::size_t s = 0; s < w; ++s)
                permuted[k * w + s] = column[from * w + s];
        }
        column.swap(permuted);
    });
}

void ParticleStore::swapParticles(std::size_t a, std::size_t b) {
    TUBEBED_ASSERT(a < size() && b < size());
    TUBEBED_ASSERT(isGhost(a) == isGhost(b));
    if (a == b)
        return;
    forEachColumn(*this, [a, b](auto& column, int slots) {
        const auto w = static_cast<std::size_t>(slots);
        for (std::size_t s = 0; s < w; ++s)
            std::swap(column[a * w + s], column[b * w + s]);
    });
}

int ParticleStore::findHistory(std::size_t particle, GlobalId partner) const {
    const GlobalId* slots = history_partner.data() + particle * history_capacity;
    for (int s = 0; s < history_capacity; ++s)
        if (slots[s] == partner)
            return s;
    return -1;
}

int ParticleStore::insertHistory(std::size_t particle, GlobalId partner) {
    TUBEBED_ASSERT(partner != no_partner);
    GlobalId* slots = history_partner.data() + particle * history_capacity;
    int free_slot = -1;
    for (int s = 0; s < history_capacity; ++s) {
        if (slots[s] == partner)
            return s;
        if (free_slot < 0 && slots[s] == no_partner)
            free_slot = s;
    }
    if (free_slot < 0)
        throw Fault("particle " + std::to_string(id[particle]) + " has more than " +
                    std::to_string(history_capacity) +
                    " simultaneous contacts (contact history full; overlaps are far too large)");
    slots[free_slot] = partner;
    historyDisplacement(particle, free_slot) = Vec3::Zero();
    return free_slot;
}

bool ParticleStore::eraseHistory(std::size_t particle, GlobalId partner) {
    const int slot = findHistory(particle, partner);
    if (slot < 0)
        return false;
    history_partner[particle * history_capacity + static_cast<std::size_t>(slot)] = no_partner;
    historyDisplacement(particle, slot) = Vec3::Zero();
    return true;
}

int ParticleStore::historyCount(std::size_t particle) const {
    const GlobalId* slots = history_partner.data() + particle * history_capacity;
    int count = 0;
    for (int s = 0; s < history_capacity; ++s)
        count += slots[s] != no_partner ? 1 : 0;
    return count;
}

ColumnBytes ParticleStore::columnBytes(Column column) {
    switch (column) {
    case Column::id:
        return bytesOf(id, 1);
    case Column::species:
        return bytesOf(species, 1);
    case Column::radius:
        return bytesOf(radius, 1);
    case Column::mass:
        return bytesOf(mass, 1);
    case Column::inertia:
        return bytesOf(inertia, 1);
    case Column::position:
        return bytesOf(position, 1);
    case Column::velocity:
        return bytesOf(velocity, 1);
    case Column::omega:
        return bytesOf(omega, 1);
    case Column::force:
        return bytesOf(force, 1);
    case Column::torque:
        return bytesOf(torque, 1);
    case Column::external_force:
        return bytesOf(external_force, 1);
    case Column::drag_coefficient:
        return bytesOf(drag_coefficient, 1);
    case Column::history_partner:
        return bytesOf(history_partner, history_capacity);
    case Column::history_displacement:
        return bytesOf(history_displacement, history_capacity);
    }
    throw InternalError("unknown particle column");
}

ConstColumnBytes ParticleStore::columnBytes(Column column) const {
    const ColumnBytes bytes = const_cast<ParticleStore*>(this)->columnBytes(column);
    return {bytes.data, bytes.bytes_per_particle};
}

std::size_t bytesPerParticle(std::span<const Column> columns) {
    static const ParticleStore empty;
    std::size_t total = 0;
    for (Column c : columns)
        total += empty.columnBytes(c).bytes_per_particle;
    return total;
}

const char* columnName(Column column) {
    switch (column) {
    case Column::id:
        return "id";
    case Column::species:
        return "species";
    case Column::radius:
        return "radius";
    case Column::mass:
        return "mass";
    case Column::inertia:
        return "inertia";
    case Column::position:
        return "position";
    case Column::velocity:
        return "velocity";
    case Column::omega:
        return "omega";
    case Column::force:
        return "force";
    case Column::torque:
        return "torque";
    case Column::external_force:
        return "external_force";
    case Column::drag_coefficient:
        return "drag_coefficient";
    case Column::history_partner:
        return "history_partner";
    case Column::history_displacement:
        return "history_displacement";
    }
    return "?";
}

} // namespace tubebed::particles
