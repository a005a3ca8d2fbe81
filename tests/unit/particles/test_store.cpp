// ParticleStore: column bookkeeping, owned/ghost ranges, reordering, contact history, column
// lists. Tolerances: none; the store only copies values.

#include "core/error.hpp"
#include "particles/store.hpp"

#include <algorithm>
#include <gtest/gtest.h>
#include <set>

namespace tubebed::particles {
namespace {

NewParticle numbered(GlobalId id) {
    NewParticle p;
    p.id = id;
    p.species = static_cast<std::int32_t>(1 + id % 2);
    p.radius = 0.001 * static_cast<double>(id);
    p.mass = 2.0 * static_cast<double>(id);
    p.inertia = 3.0 * static_cast<double>(id);
    p.position = Vec3(static_cast<double>(id), 0, 0);
    p.velocity = Vec3(0, static_cast<double>(id), 0);
    p.omega = Vec3(0, 0, static_cast<double>(id));
    return p;
}

// Fills every column of particle i from its id, so that moves can be checked column by column.
void tagAccumulators(ParticleStore& s, std::size_t i) {
    const auto v = static_cast<double>(s.id[i]);
    s.force[i] = Vec3(v, 1, 0);
    s.torque[i] = Vec3(v, 2, 0);
    s.external_force[i] = Vec3(v, 3, 0);
    const int slot = s.insertHistory(i, 100 + s.id[i]);
    s.historyDisplacement(i, slot) = Vec3(v, 4, 0);
}

void expectParticleIs(const ParticleStore& s, std::size_t i, GlobalId id) {
    const auto v = static_cast<double>(id);
    EXPECT_EQ(s.id[i], id);
    EXPECT_EQ(s.species[i], 1 + id % 2);
    EXPECT_EQ(s.radius[i], 0.001 * v);
    EXPECT_EQ(s.mass[i], 2.0 * v);
    EXPECT_EQ(s.inertia[i], 3.0 * v);
    EXPECT_EQ(s.position[i], Vec3(v, 0, 0));
    EXPECT_EQ(s.velocity[i], Vec3(0, v, 0));
    EXPECT_EQ(s.omega[i], Vec3(0, 0, v));
    EXPECT_EQ(s.force[i], Vec3(v, 1, 0));
    EXPECT_EQ(s.torque[i], Vec3(v, 2, 0));
    EXPECT_EQ(s.external_force[i], Vec3(v, 3, 0));
    EXPECT_EQ(s.historyCount(i), 1);
    const int slot = s.findHistory(i, 100 + id);
    ASSERT_GE(slot, 0);
    EXPECT_EQ(s.historyDisplacement(i, slot), Vec3(v, 4, 0));
}

void expectColumnsSized(const ParticleStore& s) {
    const std::size_t n = s.size();
    EXPECT_EQ(s.species.size(), n);
    EXPECT_EQ(s.radius.size(), n);
    EXPECT_EQ(s.mass.size(), n);
    EXPECT_EQ(s.inertia.size(), n);
    EXPECT_EQ(s.position.size(), n);
    EXPECT_EQ(s.velocity.size(), n);
    EXPECT_EQ(s.omega.size(), n);
    EXPECT_EQ(s.force.size(), n);
    EXPECT_EQ(s.torque.size(), n);
    EXPECT_EQ(s.external_force.size(), n);
    EXPECT_EQ(s.history_partner.size(), n * history_capacity);
    EXPECT_EQ(s.history_displacement.size(), n * history_capacity);
}

ParticleStore fiveParticles() {
    ParticleStore s;
    for (GlobalId id = 1; id <= 5; ++id) {
        const auto i = static_cast<std::size_t>(s.addOwned(numbered(id)));
        tagAccumulators(s, i);
    }
    return s;
}

TEST(ParticleStore, AddOwnedSetsStateAndZeroesTheRest) {
    ParticleStore s;
    const LocalIndex i = s.addOwned(numbered(7));
    EXPECT_EQ(i, 0);
    EXPECT_EQ(s.numOwned(), 1u);
    EXPECT_EQ(s.numGhosts(), 0u);
    expectColumnsSized(s);
    EXPECT_EQ(s.position[0], Vec3(7, 0, 0));
    EXPECT_EQ(s.force[0], Vec3::Zero());
    EXPECT_EQ(s.external_force[0], Vec3::Zero());
    EXPECT_EQ(s.historyCount(0), 0);
    for (int slot = 0; slot < history_capacity; ++slot)
        EXPECT_EQ(s.history_partner[static_cast<std::size_t>(slot)], no_partner);
}

TEST(ParticleStore, GhostsFollowOwnedAndAreCleared) {
    ParticleStore s = fiveParticles();
    s.resizeGhosts(3);
    EXPECT_EQ(s.numOwned(), 5u);
    EXPECT_EQ(s.numGhosts(), 3u);
    EXPECT_EQ(s.size(), 8u);
    EXPECT_TRUE(s.isGhost(5));
    EXPECT_FALSE(s.isGhost(4));
    expectColumnsSized(s);
    EXPECT_EQ(s.historyCount(6), 0);
    EXPECT_THROW(s.addOwned(numbered(9)), InternalError);
    EXPECT_THROW(s.compactOwned(std::vector<std::uint8_t>(5, 1)), InternalError);
    s.clearGhosts();
    EXPECT_EQ(s.size(), 5u);
    expectColumnsSized(s);
    for (std::size_t i = 0; i < 5; ++i)
        expectParticleIs(s, i, static_cast<GlobalId>(i + 1));
}

TEST(ParticleStore, CompactKeepsOrderAndEveryColumn) {
    ParticleStore s = fiveParticles();
    const std::vector<std::uint8_t> keep = {1, 0, 1, 1, 0};
    s.compactOwned(keep);
    ASSERT_EQ(s.numOwned(), 3u);
    expectColumnsSized(s);
    expectParticleIs(s, 0, 1);
    expectParticleIs(s, 1, 3);
    expectParticleIs(s, 2, 4);
}

TEST(ParticleStore, PermuteAndSwapMoveEveryColumn) {
    ParticleStore s = fiveParticles();
    const std::vector<LocalIndex> order = {4, 2, 0, 1, 3};
    s.permuteOwned(order);
    for (std::size_t k = 0; k < 5; ++k)
        expectParticleIs(s, k, static_cast<GlobalId>(order[k] + 1));
    s.swapParticles(0, 4);
    expectParticleIs(s, 0, 4);
    expectParticleIs(s, 4, 5);
    const std::vector<LocalIndex> not_a_permutation = {0, 0, 1, 2, 3};
    EXPECT_THROW(s.permuteOwned(not_a_permutation), InternalError);
}

TEST(ParticleStore, GrowOwnedAppendsEmptyParticles) {
    ParticleStore s = fiveParticles();
    EXPECT_EQ(s.growOwned(2), 5);
    EXPECT_EQ(s.numOwned(), 7u);
    expectColumnsSized(s);
    EXPECT_EQ(s.id[6], 0);
    EXPECT_EQ(s.historyCount(6), 0);
    expectParticleIs(s, 4, 5);
}

TEST(ParticleStore, ContactHistoryFindInsertErase) {
    ParticleStore s;
    s.addOwned(numbered(42));
    EXPECT_EQ(s.findHistory(0, 17), -1);
    const int a = s.insertHistory(0, 17);
    const int wall = s.insertHistory(0, -1); // walls use small negative ids
    EXPECT_NE(a, wall);
    EXPECT_EQ(s.insertHistory(0, 17), a); // existing partner: same slot
    EXPECT_EQ(s.findHistory(0, -1), wall);
    s.historyDisplacement(0, a) = Vec3(1, 2, 3);
    EXPECT_EQ(s.historyCount(0), 2);
    EXPECT_TRUE(s.eraseHistory(0, 17));
    EXPECT_FALSE(s.eraseHistory(0, 17));
    EXPECT_EQ(s.findHistory(0, 17), -1);
    EXPECT_EQ(s.historyCount(0), 1);
    // A freed slot is reused and starts from zero displacement.
    const int again = s.insertHistory(0, 99);
    EXPECT_EQ(again, a);
    EXPECT_EQ(s.historyDisplacement(0, again), Vec3::Zero());
}

TEST(ParticleStore, HistoryOverflowNamesTheParticle) {
    ParticleStore s;
    s.addOwned(numbered(1234));
    for (int k = 0; k < history_capacity; ++k)
        s.insertHistory(0, k);
    EXPECT_EQ(s.historyCount(0), history_capacity);
    try {
        s.insertHistory(0, 999);
        ADD_FAILURE() << "no Fault on a full history";
    } catch (const Fault& fault) {
        EXPECT_NE(std::string(fault.what()).find("1234"), std::string::npos) << fault.what();
    }
}

TEST(ParticleStore, ColumnListsAreComplete) {
    // Every column migrates, exactly once.
    std::set<int> migrating;
    for (Column c : migrating_columns)
        EXPECT_TRUE(migrating.insert(static_cast<int>(c)).second) << columnName(c);
    EXPECT_EQ(migrating.size(), static_cast<std::size_t>(Column::history_displacement) + 1);
    // Ghost columns are the contact-relevant state, and include what gather refreshes.
    const std::set<Column> ghost(ghost_columns.begin(), ghost_columns.end());
    EXPECT_EQ(ghost, (std::set<Column>{Column::id, Column::species, Column::radius, Column::mass,
                                       Column::position, Column::velocity, Column::omega}));
    for (Column c : ghost_refresh_columns)
        EXPECT_TRUE(ghost.count(c)) << columnName(c);
    // id 8, species 4, four scalars 32, six vectors 144, history 16 × (8 + 24).
    EXPECT_EQ(bytesPerParticle(migrating_columns), 8u + 4u + 32u + 144u + 16u * 32u);
    ParticleStore s = fiveParticles();
    for (Column c : migrating_columns) {
        const auto bytes = s.columnBytes(c);
        EXPECT_NE(bytes.data, nullptr) << columnName(c);
        EXPECT_GT(bytes.bytes_per_particle, 0u) << columnName(c);
    }
    EXPECT_EQ(reinterpret_cast<const Vec3*>(s.columnBytes(Column::torque).data), s.torque.data());
}

} // namespace
} // namespace tubebed::particles
