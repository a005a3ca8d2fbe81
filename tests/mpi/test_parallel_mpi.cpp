// Parallel module on several ranks: communicator, halo plans, migration and ghosts, each for
// both partitioners, on a synthetic tube-like grid. Every expectation is computed by brute
// force from the replicated grid (every rank can work out every other rank's share).
// Tolerances: none. Halo and ghost values are copies and must be bit-identical; sums are of
// small integers stored in doubles, which are exact.

#include "core/error.hpp"
#include "parallel/communicator.hpp"
#include "parallel/ghosts.hpp"
#include "parallel/halo.hpp"
#include "parallel/migration.hpp"
#include "parallel/partition.hpp"
#include "particles/store.hpp"
#include "tube_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <gtest/gtest.h>
#include <map>
#include <ostream>
#include <random>
#include <set>
#include <string>
#include <vector>

namespace tubebed {
namespace {

using parallel::CellBox;
using parallel::Communicator;
using parallel::Partition;
using particles::ParticleStore;
using testing::TubeGrid;

enum class Partitioner { slabs, metis };

void PrintTo(Partitioner kind, std::ostream* out) {
    *out << (kind == Partitioner::slabs ? "slabs" : "METIS");
}

std::string partitionerName(const ::testing::TestParamInfo<Partitioner>& info) {
    return info.param == Partitioner::slabs ? "Slabs" : "Metis";
}

// 8×8 lattice masked to a disc (52 cells per layer), 12 layers: 624 cells.
const TubeGrid& grid() {
    static const TubeGrid g = testing::makeTubeGrid(8, 12, 1.0e-3, 2.0e-3);
    return g;
}

Partition makePartition(Partitioner kind, int parts) {
    if (kind == Partitioner::slabs)
        return parallel::partitionSlabs(grid().layers, grid().cellsPerLayer(), parts);
    return parallel::partitionMetis(grid().graph, parts);
}

// Cells within graph distance `depth` of `part`'s cells, grown one ring at a time with sets.
std::set<std::int64_t> bruteNeighbourhood(const Partition& partition, int part, int depth) {
    std::set<std::int64_t> reached;
    for (std::int64_t c = 0; c < partition.numCells(); ++c)
        if (partition.owner[static_cast<std::size_t>(c)] == part)
            reached.insert(c);
    for (int ring = 0; ring < depth; ++ring) {
        std::set<std::int64_t> grown = reached;
        for (std::int64_t c : reached) {
            const auto [i, j, k] = grid().latticeOf(c);
            const std::int64_t around[] = {grid().cellAt(i - 1, j, k), grid().cellAt(i + 1, j, k),
                                           grid().cellAt(i, j - 1, k), grid().cellAt(i, j + 1, k),
                                           grid().cellAt(i, j, k - 1), grid().cellAt(i, j, k + 1)};
            for (std::int64_t d : around)
                if (d >= 0)
                    grown.insert(d);
        }
        reached.swap(grown);
    }
    return reached;
}

class ParallelTest : public ::testing::TestWithParam<Partitioner> {
protected:
    Communicator comm;
    Partition partition = makePartition(GetParam(), comm.size());
};

TEST(Communicator, ReductionsScansGathersBroadcast) {
    const Communicator comm;
    const int r = comm.rank();
    const int p = comm.size();
    EXPECT_EQ(comm.sum(r + 1), p * (p + 1) / 2);
    EXPECT_EQ(comm.min(static_cast<std::int64_t>(r) - 5), std::int64_t{-5});
    EXPECT_EQ(comm.max(0.5 * r), 0.5 * (p - 1));
    EXPECT_EQ(comm.sum(Vec3(1.0, r, -2.0)), Vec3(p, p * (p - 1) / 2.0, -2.0 * p));
    EXPECT_EQ(comm.max(Vec3(r, -r, 0)), Vec3(p - 1, 0, 0));
    EXPECT_EQ(comm.exclusiveScan(static_cast<std::int64_t>(r + 1)),
              static_cast<std::int64_t>(r * (r + 1) / 2));
    const std::vector<int> ranks = comm.allgather(r);
    for (int q = 0; q < p; ++q)
        EXPECT_EQ(ranks[static_cast<std::size_t>(q)], q);
    // Rank q contributes q+1 copies of q: variable counts.
    const std::vector<double> mine(static_cast<std::size_t>(r + 1), static_cast<double>(r));
    const std::vector<double> all = comm.allgatherv(std::span<const double>(mine));
    std::size_t at = 0;
    for (int q = 0; q < p; ++q)
        for (int k = 0; k <= q; ++k)
            EXPECT_EQ(all[at++], static_cast<double>(q));
    EXPECT_EQ(at, all.size());
    const std::string text = comm.broadcast(comm.isRoot() ? std::string("tube bed") : "");
    EXPECT_EQ(text, "tube bed");
    double values[2] = {1.0, static_cast<double>(r)};
    comm.sumInPlace(values);
    EXPECT_EQ(values[0], p);
}

TEST_P(ParallelTest, PartitionIsIdenticalOnAllRanks) {
    EXPECT_NO_THROW(parallel::checkSameOnAllRanks(comm, partition));
}

TEST_P(ParallelTest, HaloCellsAreTheGraphNeighbourhood) {
    for (int depth : {1, 2}) {
        const auto plan = parallel::HaloPlan::build(comm, grid().graph, partition, depth);
        EXPECT_NO_THROW(plan.verify());
        const std::set<std::int64_t> expected = bruteNeighbourhood(partition, comm.rank(), depth);
        std::set<std::int64_t> local(plan.localToGlobal().begin(), plan.localToGlobal().end());
        EXPECT_EQ(local, expected) << "depth " << depth;
        EXPECT_EQ(static_cast<std::size_t>(plan.numLocal()), expected.size());
        // Owned ascending, then halo by (owner, global id).
        for (LocalIndex l = 0; l + 1 < plan.numLocal(); ++l) {
            const auto a = plan.globalOf(l);
            const auto b = plan.globalOf(l + 1);
            const int oa = l < plan.numOwned() ? -1 : partition.owner[static_cast<std::size_t>(a)];
            const int ob =
                l + 1 < plan.numOwned() ? -1 : partition.owner[static_cast<std::size_t>(b)];
            EXPECT_TRUE(oa < ob || (oa == ob && a < b)) << "local " << l;
        }
        for (LocalIndex l = 0; l < plan.numOwned(); ++l)
            EXPECT_EQ(partition.owner[static_cast<std::size_t>(plan.globalOf(l))], comm.rank());
        for (std::int64_t c = 0; c < grid().numCells(); ++c) {
            const LocalIndex l = plan.localOf(c);
            if (expected.count(c)) {
                EXPECT_EQ(plan.globalOf(l), c);
            } else {
                EXPECT_EQ(l, -1);
            }
        }
        if (comm.size() > 1) {
            EXPECT_GT(plan.numHalo(), 0);
        }
    }
}

TEST_P(ParallelTest, HaloExchangeCopiesOwnerValues) {
    for (int depth : {1, 2}) {
        const auto plan = parallel::HaloPlan::build(comm, grid().graph, partition, depth);
        const auto n = static_cast<std::size_t>(plan.numLocal());
        auto value = [](std::int64_t gid, int component) {
            return 1.5 * static_cast<double>(gid) + 0.125 * component + 1.0 / 3.0;
        };
        // Scalars and 3-component values; halos start as garbage.
        for (int components : {1, 3}) {
            std::vector<double> field(n * static_cast<std::size_t>(components), -7.0);
            for (LocalIndex l = 0; l < plan.numOwned(); ++l)
                for (int c = 0; c < components; ++c)
                    field[static_cast<std::size_t>(l * components + c)] =
                        value(plan.globalOf(l), c);
            plan.exchange(std::span<double>(field), components);
            for (LocalIndex l = 0; l < plan.numLocal(); ++l)
                for (int c = 0; c < components; ++c)
                    EXPECT_EQ(field[static_cast<std::size_t>(l * components + c)],
                              value(plan.globalOf(l), c))
                        << "cell " << plan.globalOf(l) << " depth " << depth;
        }
        std::vector<Vec3> vectors(n, Vec3::Constant(-1.0));
        std::vector<std::int64_t> integers(n, -1);
        for (LocalIndex l = 0; l < plan.numOwned(); ++l) {
            const auto g = plan.globalOf(l);
            vectors[static_cast<std::size_t>(l)] = Vec3(value(g, 0), value(g, 1), value(g, 2));
            integers[static_cast<std::size_t>(l)] = 3 * g + 1;
        }
        plan.exchange(std::span<Vec3>(vectors));
        plan.exchange(std::span<std::int64_t>(integers));
        for (LocalIndex l = 0; l < plan.numLocal(); ++l) {
            const auto g = plan.globalOf(l);
            EXPECT_EQ(vectors[static_cast<std::size_t>(l)],
                      Vec3(value(g, 0), value(g, 1), value(g, 2)));
            EXPECT_EQ(integers[static_cast<std::size_t>(l)], 3 * g + 1);
        }
    }
}

TEST_P(ParallelTest, SumToOwnersAddsEveryHaloCopy) {
    for (int depth : {1, 2}) {
        const auto plan = parallel::HaloPlan::build(comm, grid().graph, partition, depth);
        const auto n = static_cast<std::size_t>(plan.numLocal());
        // Rank r deposits (gid+1)*(r+1) into every local cell; owners must end with the sum
        // over every rank holding the cell.
        std::vector<std::set<std::int64_t>> held(static_cast<std::size_t>(comm.size()));
        for (int r = 0; r < comm.size(); ++r)
            held[static_cast<std::size_t>(r)] = bruteNeighbourhood(partition, r, depth);
        auto contribution = [](std::int64_t gid, int rank) {
            return static_cast<double>((gid + 1) * (rank + 1));
        };
        std::vector<double> scalars(n);
        std::vector<Vec3> vectors(n);
        for (LocalIndex l = 0; l < plan.numLocal(); ++l) {
            const double v = contribution(plan.globalOf(l), comm.rank());
            scalars[static_cast<std::size_t>(l)] = v;
            vectors[static_cast<std::size_t>(l)] = Vec3(v, 2 * v, -v);
        }
        plan.sumToOwners(std::span<double>(scalars));
        plan.sumToOwners(std::span<Vec3>(vectors));
        for (LocalIndex l = 0; l < plan.numLocal(); ++l) {
            const auto g = plan.globalOf(l);
            double expected = 0;
            if (l < plan.numOwned())
                for (int r = 0; r < comm.size(); ++r)
                    if (held[static_cast<std::size_t>(r)].count(g))
                        expected += contribution(g, r);
            EXPECT_EQ(scalars[static_cast<std::size_t>(l)], expected) << "cell " << g;
            EXPECT_EQ(vectors[static_cast<std::size_t>(l)],
                      Vec3(expected, 2 * expected, -expected));
        }
    }
}

// ---- particles ----

constexpr std::int64_t ids_per_rank = 1000000;

// A cell and a point strictly inside its box, drawn from `rng`.
Vec3 pointInCell(std::int64_t cell, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> unit(0.02, 0.98);
    const CellBox& box = grid().boxes[static_cast<std::size_t>(cell)];
    Vec3 p;
    for (int k = 0; k < 3; ++k)
        p[k] = box.lo[k] + unit(rng) * (box.hi[k] - box.lo[k]);
    return p;
}

// Particles of rank `rank` with every column random, placed in the rank's own cells; the same
// on every rank that calls it (seeded by rank), so each rank can rebuild everyone's particles.
ParticleStore randomParticles(int rank, const Partition& partition, std::size_t count) {
    std::mt19937_64 rng(977 + static_cast<std::uint64_t>(rank));
    std::uniform_real_distribution<double> real(-1.0, 1.0);
    auto vec = [&] { return Vec3(real(rng), real(rng), real(rng)); };
    const std::vector<std::int64_t> cells = partition.cellsOf(rank);
    std::uniform_int_distribution<std::size_t> pick(0, cells.size() - 1);
    ParticleStore store;
    for (std::size_t i = 0; i < count; ++i) {
        particles::NewParticle p;
        p.id = rank * ids_per_rank + static_cast<std::int64_t>(i);
        p.species = 1 + static_cast<std::int32_t>(i % 3);
        p.radius = 1e-3 * (1.5 + real(rng));
        p.mass = 1e-5 * (2 + real(rng));
        p.inertia = 1e-11 * (2 + real(rng));
        p.position = pointInCell(cells[pick(rng)], rng);
        p.velocity = vec();
        p.omega = vec();
        const auto k = static_cast<std::size_t>(store.addOwned(p));
        store.force[k] = vec();
        store.torque[k] = vec();
        store.external_force[k] = vec();
        const int contacts = static_cast<int>(i % (particles::history_capacity + 1));
        for (int s = 0; s < contacts; ++s) {
            const GlobalId partner = s < 2 ? -1 - s : static_cast<GlobalId>(rng() % 5000);
            const int slot = store.insertHistory(k, partner);
            store.historyDisplacement(k, slot) = vec();
        }
    }
    return store;
}

// Every column of particle i as bytes, in migrating-column order.
std::vector<std::byte> record(const ParticleStore& store, std::size_t i) {
    std::vector<std::byte> bytes;
    for (particles::Column column : particles::migrating_columns) {
        const auto col = store.columnBytes(column);
        const std::byte* begin = col.data + i * col.bytes_per_particle;
        bytes.insert(bytes.end(), begin, begin + col.bytes_per_particle);
    }
    return bytes;
}

std::int64_t cellContaining(const Vec3& p) {
    const auto i = static_cast<int>(std::floor(p.x() / grid().cell_size));
    const auto j = static_cast<int>(std::floor(p.y() / grid().cell_size));
    const auto k = static_cast<int>(std::floor(p.z() / grid().layer_height));
    return grid().cellAt(i, j, k);
}

TEST_P(ParallelTest, MigrationMovesEveryColumnExactlyOnce) {
    const int me = comm.rank();
    const std::size_t per_rank = 150;
    // Destination of particle i of rank r: deleted for every 10th, else the owner of a random
    // cell (so most particles cross a partition boundary when there are several ranks).
    auto destinations = [&](int rank) {
        std::mt19937_64 rng(31 + static_cast<std::uint64_t>(rank));
        std::uniform_int_distribution<std::int64_t> cell(0, grid().numCells() - 1);
        std::vector<int> d(per_rank);
        for (std::size_t i = 0; i < per_rank; ++i)
            d[i] = i % 10 == 7 ? -1 : partition.owner[static_cast<std::size_t>(cell(rng))];
        return d;
    };
    ParticleStore store = randomParticles(me, partition, per_rank);
    store.resizeGhosts(5); // must be dropped, not migrated
    const std::vector<int> destination = destinations(me);
    const auto counts = parallel::migrate(comm, store, destination);

    std::map<GlobalId, std::vector<std::byte>> expected;
    std::int64_t deleted = 0;
    for (int r = 0; r < comm.size(); ++r) {
        const ParticleStore source = randomParticles(r, partition, per_rank);
        const std::vector<int> d = destinations(r);
        for (std::size_t i = 0; i < per_rank; ++i) {
            if (d[i] == me)
                expected[source.id[i]] = record(source, i);
            if (r == me && d[i] < 0)
                ++deleted;
        }
    }
    EXPECT_EQ(store.numGhosts(), 0u);
    EXPECT_EQ(store.numOwned(), expected.size());
    EXPECT_EQ(counts.deleted, deleted);
    EXPECT_EQ(counts.received + static_cast<std::int64_t>(per_rank) - counts.sent - counts.deleted,
              static_cast<std::int64_t>(store.numOwned()));
    std::set<GlobalId> seen;
    for (std::size_t i = 0; i < store.numOwned(); ++i) {
        EXPECT_TRUE(seen.insert(store.id[i]).second) << "particle " << store.id[i] << " twice";
        const auto it = expected.find(store.id[i]);
        if (it == expected.end()) {
            ADD_FAILURE() << "unexpected particle " << store.id[i];
            continue;
        }
        EXPECT_TRUE(record(store, i) == it->second) << "columns differ for " << store.id[i];
    }
    const std::int64_t total_after = comm.sum(static_cast<std::int64_t>(store.numOwned()));
    EXPECT_EQ(total_after, static_cast<std::int64_t>(per_rank) * comm.size() - comm.sum(deleted));
    if (comm.size() > 1) {
        EXPECT_GT(comm.sum(counts.sent), 0);
    }
}

// The ghost columns of one particle, gathered from every rank, as doubles (ids < 2^53).
constexpr std::size_t ghost_record = 13;
void appendGhostRecord(const ParticleStore& s, std::size_t i, std::vector<double>& out) {
    out.push_back(static_cast<double>(s.id[i]));
    out.push_back(s.species[i]);
    out.push_back(s.radius[i]);
    out.push_back(s.mass[i]);
    for (const Vec3* v : {&s.position[i], &s.velocity[i], &s.omega[i]})
        for (int k = 0; k < 3; ++k)
            out.push_back((*v)[k]);
}

struct OwnerView {
    int rank;
    std::vector<double> columns; // ghost_record values
};

std::map<GlobalId, OwnerView> allOwnedParticles(const Communicator& comm,
                                                const ParticleStore& store) {
    std::vector<double> mine;
    for (std::size_t i = 0; i < store.numOwned(); ++i)
        appendGhostRecord(store, i, mine);
    const std::vector<int> counts = comm.allgather(static_cast<int>(store.numOwned()));
    const std::vector<double> all = comm.allgatherv(std::span<const double>(mine));
    std::map<GlobalId, OwnerView> result;
    std::size_t at = 0;
    for (int r = 0; r < comm.size(); ++r)
        for (int k = 0; k < counts[static_cast<std::size_t>(r)]; ++k) {
            OwnerView view{r, std::vector<double>(
                                  all.begin() + static_cast<std::ptrdiff_t>(at),
                                  all.begin() + static_cast<std::ptrdiff_t>(at + ghost_record))};
            result[static_cast<GlobalId>(all[at])] = view;
            at += ghost_record;
        }
    return result;
}

// Point-to-box distance written out independently of the library's.
double bruteDistance(const Vec3& p, const CellBox& b) {
    double squared = 0;
    for (int k = 0; k < 3; ++k) {
        const double below = b.lo[k] - p[k];
        const double above = p[k] - b.hi[k];
        const double gap = below > 0 ? below : (above > 0 ? above : 0);
        squared += gap * gap;
    }
    return std::sqrt(squared);
}

// Ranks (other than the owner) that must hold a ghost of a particle at p.
std::set<int> bruteGhostHolders(const Partition& partition, const Vec3& p, int owner,
                                double distance) {
    std::set<int> holders;
    for (std::int64_t c = 0; c < partition.numCells(); ++c) {
        const int q = partition.owner[static_cast<std::size_t>(c)];
        if (q != owner && !holders.count(q) &&
            bruteDistance(p, grid().boxes[static_cast<std::size_t>(c)]) <= distance)
            holders.insert(q);
    }
    return holders;
}

void expectGhostsMatchOwners(const Communicator& comm, const ParticleStore& store,
                             const Partition& partition, double distance) {
    const auto owners = allOwnedParticles(comm, store);
    std::set<GlobalId> expected;
    for (const auto& [id, view] : owners) {
        const Vec3 p(view.columns[4], view.columns[5], view.columns[6]);
        if (bruteGhostHolders(partition, p, view.rank, distance).count(comm.rank()))
            expected.insert(id);
    }
    std::set<GlobalId> ghosts;
    for (std::size_t g = store.numOwned(); g < store.size(); ++g) {
        EXPECT_TRUE(ghosts.insert(store.id[g]).second) << "ghost " << store.id[g] << " twice";
        std::vector<double> columns;
        appendGhostRecord(store, g, columns);
        const auto it = owners.find(store.id[g]);
        if (it == owners.end()) {
            ADD_FAILURE() << "ghost of unknown particle " << store.id[g];
            continue;
        }
        EXPECT_NE(it->second.rank, comm.rank());
        EXPECT_EQ(columns, it->second.columns) << "ghost " << store.id[g];
    }
    EXPECT_EQ(ghosts, expected);
}

TEST_P(ParallelTest, RowsMigratedWithTheirParticlesStayTheirs) {
    // Row i of particle id g: (g mod 5) records, each (g, k): after the same destinations move
    // both, row i must be the row of the particle now at i, empty rows and deletions included.
    struct Record {
        GlobalId id;
        int k;
    };
    const int me = comm.rank();
    const std::size_t per_rank = 120;
    ParticleStore store = randomParticles(me, partition, per_rank);
    std::mt19937_64 rng(57 + static_cast<std::uint64_t>(me));
    std::uniform_int_distribution<int> rank(-1, comm.size() - 1);
    std::vector<int> destination(per_rank);
    std::vector<std::int32_t> start{0};
    std::vector<Record> records;
    for (std::size_t i = 0; i < per_rank; ++i) {
        destination[i] = rank(rng);
        const auto length = static_cast<int>(store.id[i] % 5);
        for (int k = 0; k < length; ++k)
            records.push_back({store.id[i], k});
        start.push_back(static_cast<std::int32_t>(records.size()));
    }
    parallel::migrateRows(comm, destination, start, records);
    parallel::migrate(comm, store, destination);
    ASSERT_EQ(start.size(), store.numOwned() + 1);
    ASSERT_EQ(static_cast<std::size_t>(start.back()), records.size());
    for (std::size_t i = 0; i < store.numOwned(); ++i) {
        ASSERT_EQ(start[i + 1] - start[i], static_cast<std::int32_t>(store.id[i] % 5))
            << "particle " << store.id[i];
        for (std::int32_t k = start[i]; k < start[i + 1]; ++k) {
            EXPECT_EQ(records[static_cast<std::size_t>(k)].id, store.id[i]);
            EXPECT_EQ(records[static_cast<std::size_t>(k)].k, k - start[i]);
        }
    }
}

TEST_P(ParallelTest, GhostsAreExactlyTheParticlesNearOtherRanks) {
    const double max_distance = 2.5e-3;
    const parallel::GhostRegions regions(comm, partition, grid().boxes, max_distance);
    ParticleStore store = randomParticles(comm.rank(), partition, 400);
    for (double distance : {1.2e-3, 2.5e-3}) {
        auto plan = parallel::GhostPlan::build(comm, store, regions, distance);
        EXPECT_EQ(plan.numGhosts(), store.numGhosts());
        expectGhostsMatchOwners(comm, store, partition, distance);
        if (comm.size() > 1) {
            EXPECT_GT(comm.sum(static_cast<std::int64_t>(store.numGhosts())), 0);
        }

        // Owners move; gather must copy their new state into the ghosts.
        std::mt19937_64 rng(5 + static_cast<std::uint64_t>(comm.rank()));
        std::uniform_real_distribution<double> real(-1.0, 1.0);
        const ParticleStore before = store;
        for (std::size_t i = 0; i < store.numOwned(); ++i) {
            store.position[i] += 1e-4 * Vec3(real(rng), real(rng), real(rng));
            store.velocity[i] = Vec3(real(rng), real(rng), real(rng));
            store.omega[i] = Vec3(real(rng), real(rng), real(rng));
        }
        plan.gather(store);
        const auto owners = allOwnedParticles(comm, store);
        for (std::size_t g = store.numOwned(); g < store.size(); ++g) {
            std::vector<double> columns;
            appendGhostRecord(store, g, columns);
            EXPECT_EQ(columns, owners.at(store.id[g]).columns) << "after gather";
        }

        // Each holder rank r adds (r+1, 2(r+1), id mod 7) to the force of its ghost; the owner
        // starts from zero and must end with the sum over the holders.
        for (std::size_t i = 0; i < store.numOwned(); ++i) {
            store.force[i].setZero();
            store.torque[i] = Vec3(1, 1, 1);
        }
        const double r1 = comm.rank() + 1;
        for (std::size_t g = store.numOwned(); g < store.size(); ++g) {
            store.force[g] = Vec3(r1, 2 * r1, static_cast<double>(store.id[g] % 7));
            store.torque[g] = Vec3(-r1, 0, 3 * r1);
        }
        plan.scatterAdd(store);
        for (std::size_t i = 0; i < store.numOwned(); ++i) {
            Vec3 force = Vec3::Zero();
            Vec3 torque(1, 1, 1);
            for (int q : bruteGhostHolders(partition, before.position[i], comm.rank(), distance)) {
                force += Vec3(q + 1, 2 * (q + 1), static_cast<double>(store.id[i] % 7));
                torque += Vec3(-(q + 1), 0, 3 * (q + 1));
            }
            EXPECT_EQ(store.force[i], force) << "particle " << store.id[i];
            EXPECT_EQ(store.torque[i], torque) << "particle " << store.id[i];
        }
        for (std::size_t g = store.numOwned(); g < store.size(); ++g) {
            EXPECT_EQ(store.force[g], Vec3::Zero());
            EXPECT_EQ(store.torque[g], Vec3::Zero());
        }
        // Back to the unmoved particles (inside their owners' cells, as the regions require).
        store = before;
        store.clearGhosts();
    }
}

TEST_P(ParallelTest, GhostPlanWithoutPrebuiltRegions) {
    ParticleStore store = randomParticles(comm.rank(), partition, 200);
    const double distance = 1.5e-3;
    auto plan = parallel::GhostPlan::build(comm, store, partition, grid().boxes, distance);
    expectGhostsMatchOwners(comm, store, partition, distance);
    // A plan must refuse a store whose layout changed since it was built.
    store.clearGhosts();
    store.addOwned(particles::NewParticle{});
    EXPECT_THROW(plan.gather(store), InternalError);
}

TEST_P(ParallelTest, MigrateThenGhostsCycle) {
    // A DEM-like cycle: move particles, send them to the owner of their new cell, rebuild the
    // ghosts; twice, so that a rebuilt plan after migration is exercised.
    ParticleStore store = randomParticles(comm.rank(), partition, 300);
    std::mt19937_64 rng(77 + static_cast<std::uint64_t>(comm.rank()));
    std::uniform_real_distribution<double> real(-1.0, 1.0);
    const std::int64_t total = comm.sum(static_cast<std::int64_t>(store.numOwned()));
    for (int cycle = 0; cycle < 2; ++cycle) {
        std::vector<int> destination(store.numOwned());
        for (std::size_t i = 0; i < store.numOwned(); ++i) {
            Vec3 moved = store.position[i] + 1.5e-3 * Vec3(real(rng), real(rng), real(rng));
            std::int64_t cell = cellContaining(moved);
            if (cell < 0) { // left the grid: stay where it was
                moved = store.position[i];
                cell = cellContaining(moved);
            }
            store.position[i] = moved;
            destination[i] = partition.owner[static_cast<std::size_t>(cell)];
        }
        parallel::migrate(comm, store, destination);
        for (std::size_t i = 0; i < store.numOwned(); ++i)
            EXPECT_EQ(partition.owner[static_cast<std::size_t>(cellContaining(store.position[i]))],
                      comm.rank());
        EXPECT_EQ(comm.sum(static_cast<std::int64_t>(store.numOwned())), total);
        auto plan = parallel::GhostPlan::build(comm, store, partition, grid().boxes, 1.0e-3);
        expectGhostsMatchOwners(comm, store, partition, 1.0e-3);
    }
}

INSTANTIATE_TEST_SUITE_P(Partitioners, ParallelTest,
                         ::testing::Values(Partitioner::slabs, Partitioner::metis),
                         partitionerName);

// Run only by the failure-propagation check in CMakeLists.txt: fails on the last rank alone,
// which must still make rank 0 report the test as failed.
TEST(MpiMain, DISABLED_FailsOnLastRankOnly) {
    const Communicator comm;
    EXPECT_NE(comm.rank(), comm.size() - 1) << "deliberate failure on the last rank";
}

} // namespace
} // namespace tubebed
