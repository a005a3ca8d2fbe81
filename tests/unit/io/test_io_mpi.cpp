// Output writers on 2 ranks: particle and field snapshots from a synthetic partition, read back
// with plain serial HDF5 (every row present exactly once, values and times exact, the case
// text stored), and the XDMF sidecars well formed with every DataItem naming a dataset of the
// stated shape. Data are only copied, so every comparison is exact.

#include "core/error.hpp"
#include "h5_read.hpp"
#include "io/bed_heights.hpp"
#include "io/field_writer.hpp"
#include "io/particle_writer.hpp"
#include "parallel/communicator.hpp"
#include "xml_check.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <numeric>
#include <sstream>

namespace tubebed {
namespace {

namespace fs = std::filesystem;
using testing::H5File;

// A fresh folder for one test, the same on every rank.
fs::path outputFolder(const parallel::Communicator& comm, const std::string& name) {
    const fs::path folder = fs::path(TUBEBED_BINARY_DIR) / "test-output" / "io" / name;
    if (comm.isRoot()) {
        fs::remove_all(folder);
        fs::create_directories(folder);
    }
    comm.barrier();
    return folder;
}

std::string readText(const fs::path& path) {
    std::ifstream in(path);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

const std::string case_text = "# Resolved case\nname: io-test\ntime:\n  end: 1.0\n";

// --------------------------------------------------------------------------- particles

constexpr int num_particles = 13;

// Every column of particle `id` in snapshot `snapshot` is a distinct exact value.
double value(GlobalId id, int snapshot, int column, int component) {
    return static_cast<double>(id) * 1000.0 + snapshot * 100.0 + column * 10.0 + component + 0.125;
}
Vec3 vector(GlobalId id, int snapshot, int column) {
    return {value(id, snapshot, column, 0), value(id, snapshot, column, 1),
            value(id, snapshot, column, 2)};
}
std::int32_t speciesOf(GlobalId id) {
    return 1 + static_cast<std::int32_t>(id % 2);
}
double timeOf(int snapshot) {
    return 0.01 * snapshot + 0.5;
}

// The owner of each particle changes between snapshots, as after migration; in snapshot 2
// rank 0 owns none.
int ownerOf(GlobalId id, int snapshot, int ranks) {
    if (snapshot == 0)
        return static_cast<int>(id % ranks);
    if (snapshot == 1)
        return id < 4 ? 0 : ranks - 1;
    return ranks - 1;
}

struct ParticleData {
    std::vector<GlobalId> id;
    std::vector<std::int32_t> species;
    std::vector<Real> radius;
    std::vector<Vec3> position, velocity, omega, force_fluid, force_contact;

    io::ParticleColumns columns() const {
        return {id, species, radius, position, velocity, omega, force_fluid, force_contact};
    }
};

ParticleData ownedParticles(int snapshot, int rank, int ranks) {
    ParticleData data;
    for (GlobalId id = num_particles - 1; id >= 0; --id) { // descending: order is free
        if (ownerOf(id, snapshot, ranks) != rank)
            continue;
        data.id.push_back(id);
        data.species.push_back(speciesOf(id));
        data.radius.push_back(value(id, snapshot, 0, 0));
        data.position.push_back(vector(id, snapshot, 1));
        data.velocity.push_back(vector(id, snapshot, 2));
        data.omega.push_back(vector(id, snapshot, 3));
        data.force_fluid.push_back(vector(id, snapshot, 4));
        data.force_contact.push_back(vector(id, snapshot, 5));
    }
    return data;
}

void expectVectorColumn(const H5File& file, const std::string& dataset,
                        const std::vector<std::int64_t>& ids, int snapshot, int column) {
    ASSERT_EQ(file.shape(dataset), (std::vector<hsize_t>{ids.size(), 3})) << dataset;
    const std::vector<double> rows = file.readDoubles(dataset);
    for (std::size_t row = 0; row < ids.size(); ++row)
        for (int c = 0; c < 3; ++c)
            ASSERT_EQ(rows[3 * row + static_cast<std::size_t>(c)],
                      value(ids[row], snapshot, column, c))
                << dataset << " row " << row << " (id " << ids[row] << ")";
}

TEST(ParticleWriter, SnapshotsFromTwoRanksReadBackExactly) {
    const parallel::Communicator comm;
    const fs::path folder = outputFolder(comm, "particles");
    const fs::path path = folder / "particles.h5";
    // Contacts are reported in snapshot 1 only, one list per rank (rank 0: one, the last: two).
    const std::vector<std::array<GlobalId, 2>> pairs_0 = {{0, 1}};
    const std::vector<Real> force_0 = {1.5};
    const std::vector<std::array<GlobalId, 2>> pairs_1 = {{5, 6}, {7, -1}};
    const std::vector<Real> force_1 = {2.25, 0.75};
    {
        io::ParticleWriter writer(comm, path.string(), case_text);
        for (int snapshot = 0; snapshot < 3; ++snapshot) {
            const ParticleData data = ownedParticles(snapshot, comm.rank(), comm.size());
            const bool last = comm.rank() == comm.size() - 1;
            const io::ContactList contacts{last ? pairs_1 : pairs_0, last ? force_1 : force_0};
            writer.write(10 * snapshot, timeOf(snapshot), data.columns(),
                         snapshot == 1 ? &contacts : nullptr);
        }
        EXPECT_EQ(writer.snapshots(), 3);
    }
    comm.barrier();

    const H5File file(path.string());
    EXPECT_EQ(file.stringAttribute("/", "case_yaml"), case_text);
    EXPECT_EQ(file.members("/"), (std::vector<std::string>{"polyvertex", "step_00000000",
                                                           "step_00000010", "step_00000020"}));
    // One vertex-cell list for the one particle count, 0..N-1 in order over the ranks' blocks.
    EXPECT_EQ(file.members("/polyvertex"), (std::vector<std::string>{"n_13"}));
    std::vector<std::int64_t> vertices(num_particles);
    std::iota(vertices.begin(), vertices.end(), std::int64_t{0});
    EXPECT_EQ(file.readInt64("/polyvertex/n_13"), vertices);
    for (int snapshot = 0; snapshot < 3; ++snapshot) {
        const std::string group = "/step_000000" + std::to_string(snapshot) + "0";
        SCOPED_TRACE(group);
        EXPECT_EQ(file.doubleAttribute(group, "time"), timeOf(snapshot));
        const std::vector<std::int64_t> ids = file.readInt64(group + "/id");
        std::vector<std::int64_t> sorted = ids;
        std::sort(sorted.begin(), sorted.end());
        std::vector<std::int64_t> every(num_particles);
        for (int i = 0; i < num_particles; ++i)
            every[static_cast<std::size_t>(i)] = i;
        ASSERT_EQ(sorted, every) << "every particle exactly once";
        // Rows follow the ranks: rank 0's block first.
        for (std::size_t row = 1; row < ids.size(); ++row)
            EXPECT_LE(ownerOf(ids[row - 1], snapshot, comm.size()),
                      ownerOf(ids[row], snapshot, comm.size()));

        const std::vector<std::int32_t> species = file.readInt32(group + "/species");
        const std::vector<double> radius = file.readDoubles(group + "/radius");
        ASSERT_EQ(species.size(), ids.size());
        ASSERT_EQ(radius.size(), ids.size());
        for (std::size_t row = 0; row < ids.size(); ++row) {
            EXPECT_EQ(species[row], speciesOf(ids[row]));
            EXPECT_EQ(radius[row], value(ids[row], snapshot, 0, 0));
        }
        expectVectorColumn(file, group + "/position", ids, snapshot, 1);
        expectVectorColumn(file, group + "/velocity", ids, snapshot, 2);
        expectVectorColumn(file, group + "/omega", ids, snapshot, 3);
        expectVectorColumn(file, group + "/force_fluid", ids, snapshot, 4);
        expectVectorColumn(file, group + "/force_contact", ids, snapshot, 5);
        EXPECT_EQ(file.exists(group + "/contacts"), snapshot == 1);
    }

    // Contacts: rank 0's row, then the last rank's two (in 2-rank runs).
    struct Row {
        std::int64_t a, b;
        double force;
    };
    const hid_t type = H5Tcreate(H5T_COMPOUND, sizeof(Row));
    H5Tinsert(type, "id_a", HOFFSET(Row, a), H5T_NATIVE_INT64);
    H5Tinsert(type, "id_b", HOFFSET(Row, b), H5T_NATIVE_INT64);
    H5Tinsert(type, "force", HOFFSET(Row, force), H5T_NATIVE_DOUBLE);
    const std::vector<Row> rows = file.read<Row>("/step_00000010/contacts", type);
    H5Tclose(type);
    std::vector<std::tuple<std::int64_t, std::int64_t, double>> got, expected;
    for (const Row& row : rows)
        got.emplace_back(row.a, row.b, row.force);
    for (int r = 0; r < comm.size(); ++r) {
        const bool last = r == comm.size() - 1;
        const auto& pairs = last ? pairs_1 : pairs_0;
        const auto& force = last ? force_1 : force_0;
        for (std::size_t k = 0; k < pairs.size(); ++k)
            expected.emplace_back(pairs[k][0], pairs[k][1], force[k]);
    }
    EXPECT_EQ(got, expected);
}

TEST(ParticleWriter, RejectsColumnsOfDifferentLengthOnEveryRank) {
    const parallel::Communicator comm;
    const fs::path folder = outputFolder(comm, "particles-bad");
    io::ParticleWriter writer(comm, (folder / "particles.h5").string(), case_text);
    ParticleData data = ownedParticles(0, comm.rank(), comm.size());
    if (comm.isRoot())
        data.radius.pop_back(); // only rank 0 is wrong; every rank must throw, none may hang
    EXPECT_THROW(writer.write(0, 0.0, data.columns()), InternalError);
}

// This rank's particles of snapshot 0 (every size()-th id) in a store, each column set as in
// ownedParticles.
particles::ParticleStore storeOfThisRank(const parallel::Communicator& comm) {
    particles::ParticleStore store;
    for (GlobalId id = comm.rank(); id < num_particles; id += comm.size()) {
        particles::NewParticle p;
        p.id = id;
        p.species = speciesOf(id);
        p.radius = value(id, 0, 0, 0);
        p.position = vector(id, 0, 1);
        p.velocity = vector(id, 0, 2);
        p.omega = vector(id, 0, 3);
        const auto i = static_cast<std::size_t>(store.addOwned(p));
        store.external_force[i] = vector(id, 0, 4);
        store.force[i] = vector(id, 0, 5);
    }
    return store;
}

TEST(ParticleWriter, WritesTheOwnedParticlesOfAStore) {
    const parallel::Communicator comm;
    const fs::path folder = outputFolder(comm, "particles-store");
    particles::ParticleStore store = storeOfThisRank(comm);
    store.resizeGhosts(2); // ghosts are copies of other ranks' particles: never written
    {
        io::ParticleWriter writer(comm, (folder / "particles.h5").string(), case_text);
        writer.write(0, 0.0, store);
    }
    comm.barrier();
    const H5File file((folder / "particles.h5").string());
    std::vector<std::int64_t> ids = file.readInt64("/step_00000000/id");
    ASSERT_EQ(ids.size(), static_cast<std::size_t>(num_particles));
    expectVectorColumn(file, "/step_00000000/position", ids, 0, 1);
    // An explicit drag: force_fluid is external_force, force_contact is force.
    expectVectorColumn(file, "/step_00000000/force_fluid", ids, 0, 4);
    expectVectorColumn(file, "/step_00000000/force_contact", ids, 0, 5);
}

TEST(ParticleWriter, AddsASemiImplicitDragBackIntoTheFluidForce) {
    // With drag_treatment semi_implicit, external_force holds β u_f and the integrator adds
    // −β v: the written fluid force is external_force − β v, the force the particle feels.
    const parallel::Communicator comm;
    const fs::path folder = outputFolder(comm, "particles-implicit");
    particles::ParticleStore store = storeOfThisRank(comm);
    const auto beta = [](GlobalId id) { return 0.25 * static_cast<Real>(id + 1); };
    for (std::size_t i = 0; i < store.numOwned(); ++i) // one particle without drag too
        store.drag_coefficient[i] = store.id[i] == 0 ? 0.0 : beta(store.id[i]);
    {
        io::ParticleWriter writer(comm, (folder / "particles.h5").string(), case_text);
        writer.write(0, 0.0, store);
    }
    comm.barrier();
    const H5File file((folder / "particles.h5").string());
    const std::vector<std::int64_t> ids = file.readInt64("/step_00000000/id");
    const std::vector<double> rows = file.readDoubles("/step_00000000/force_fluid");
    ASSERT_EQ(rows.size(), 3 * ids.size());
    for (std::size_t row = 0; row < ids.size(); ++row) {
        const GlobalId id = ids[row];
        const Vec3 expected = vector(id, 0, 4) - (id == 0 ? 0.0 : beta(id)) * vector(id, 0, 2);
        for (int c = 0; c < 3; ++c) // the same operations as the writer's: equal to the bit
            EXPECT_EQ(rows[3 * row + static_cast<std::size_t>(c)], expected[c]) << "id " << id;
    }
}

TEST(BedHeights, OfADistributedBedAreThoseOfTheWholeBed) {
    const parallel::Communicator comm;
    // 230 particles, two layers with a few misplaced and stray ones, dealt out over the ranks.
    std::vector<Real> z, radius;
    std::vector<std::int32_t> species;
    particles::ParticleStore store;
    for (GlobalId id = 0; id < 230; ++id) {
        const std::int32_t kind = id < 100 ? 2 : 1;
        const Real height = (id < 100 ? 0.002 : 0.035) + 0.0003 * static_cast<Real>(id % 100) +
                            (id % 37 == 0 ? 0.05 : 0.0);
        z.push_back(height);
        radius.push_back(kind == 1 ? 0.003 : 0.0024);
        species.push_back(kind);
        if (id % comm.size() == comm.rank()) {
            particles::NewParticle p;
            p.id = id;
            p.species = kind;
            p.radius = radius.back();
            p.position = Vec3(0.001, -0.002, height);
            store.addOwned(p);
        }
    }
    const io::BedHeights whole = io::bedHeights(z, radius, species);
    const io::BedHeights distributed = io::bedHeights(comm, store);
    // The same numbers in a different order: sorting makes the result independent of it.
    EXPECT_EQ(distributed.z_top, whole.z_top);
    EXPECT_EQ(distributed.z_int, whole.z_int);
    EXPECT_GT(whole.z_int, 0.02);
    EXPECT_LT(whole.z_int, 0.04);
}

// ------------------------------------------------------------------------------ fields

// A box of nx × ny × nz hexahedra numbered layer by layer, VTK vertex order.
struct BoxMesh {
    std::vector<Vec3> points;
    std::vector<GlobalId> cells;
    GlobalId numCells() const { return static_cast<GlobalId>(cells.size() / 8); }
};

BoxMesh boxMesh(int nx, int ny, int nz) {
    BoxMesh mesh;
    auto point = [&](int i, int j, int k) {
        return static_cast<GlobalId>((k * (ny + 1) + j) * (nx + 1) + i);
    };
    for (int k = 0; k <= nz; ++k)
        for (int j = 0; j <= ny; ++j)
            for (int i = 0; i <= nx; ++i)
                mesh.points.emplace_back(0.001 * i, 0.002 * j, 0.005 * k);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                for (int layer = 0; layer < 2; ++layer) {
                    mesh.cells.push_back(point(i, j, k + layer));
                    mesh.cells.push_back(point(i + 1, j, k + layer));
                    mesh.cells.push_back(point(i + 1, j + 1, k + layer));
                    mesh.cells.push_back(point(i, j + 1, k + layer));
                }
    return mesh;
}

double cellValue(GlobalId cell, int snapshot, int field, int component) {
    return static_cast<double>(cell) + 0.001 * snapshot + 0.1 * field + 0.01 * component - 7.0;
}

struct CellData {
    std::vector<GlobalId> cells;
    std::vector<Real> eps, p;
    std::vector<Vec3> U;
    io::CellFields fields() const { return {cells, eps, U, p}; }
};

// Snapshot 0: slabs (rank r owns one contiguous block), given in scrambled order; snapshot 1:
// interleaved ownership (cell % 3 == 0 on rank 0), many runs of ids per rank.
CellData ownedCells(GlobalId num_cells, int snapshot, int rank, int ranks) {
    CellData data;
    for (GlobalId c = 0; c < num_cells; ++c) {
        const GlobalId cell = (c * 7) % num_cells; // 7 is coprime to the cell counts used
        const int owner = snapshot == 0 ? static_cast<int>(cell * ranks / num_cells)
                                        : (cell % 3 == 0 ? 0 : ranks - 1);
        if (owner != rank)
            continue;
        data.cells.push_back(cell);
        data.eps.push_back(cellValue(cell, snapshot, 0, 0));
        data.U.emplace_back(cellValue(cell, snapshot, 1, 0), cellValue(cell, snapshot, 1, 1),
                            cellValue(cell, snapshot, 1, 2));
        data.p.push_back(cellValue(cell, snapshot, 2, 0));
    }
    return data;
}

TEST(FieldWriter, SnapshotsInGlobalCellOrderFromAnyPartition) {
    const parallel::Communicator comm;
    const fs::path folder = outputFolder(comm, "fields");
    const fs::path path = folder / "fields.h5";
    const BoxMesh mesh = boxMesh(3, 2, 4);
    const GlobalId n = mesh.numCells();
    {
        io::FieldWriter writer(comm, path.string(), case_text, mesh.points, mesh.cells);
        EXPECT_EQ(writer.numCells(), n);
        for (int snapshot = 0; snapshot < 2; ++snapshot)
            writer.write(snapshot, timeOf(snapshot),
                         ownedCells(n, snapshot, comm.rank(), comm.size()).fields());
    }
    comm.barrier();

    const H5File file(path.string());
    EXPECT_EQ(file.stringAttribute("/", "case_yaml"), case_text);
    ASSERT_EQ(file.shape("/mesh/points"), (std::vector<hsize_t>{mesh.points.size(), 3}));
    const std::vector<double> points = file.readDoubles("/mesh/points");
    for (std::size_t i = 0; i < mesh.points.size(); ++i)
        for (int c = 0; c < 3; ++c)
            ASSERT_EQ(points[3 * i + static_cast<std::size_t>(c)], mesh.points[i][c]);
    ASSERT_EQ(file.shape("/mesh/cells"), (std::vector<hsize_t>{static_cast<hsize_t>(n), 8}));
    EXPECT_EQ(file.readInt64("/mesh/cells"), mesh.cells);

    for (int snapshot = 0; snapshot < 2; ++snapshot) {
        const std::string group = "/step_0000000" + std::to_string(snapshot);
        SCOPED_TRACE(group);
        EXPECT_EQ(file.doubleAttribute(group, "time"), timeOf(snapshot));
        const std::vector<double> eps = file.readDoubles(group + "/eps");
        const std::vector<double> p = file.readDoubles(group + "/p");
        const std::vector<double> U = file.readDoubles(group + "/U");
        ASSERT_EQ(eps.size(), static_cast<std::size_t>(n));
        ASSERT_EQ(p.size(), static_cast<std::size_t>(n));
        ASSERT_EQ(file.shape(group + "/U"), (std::vector<hsize_t>{static_cast<hsize_t>(n), 3}));
        for (GlobalId cell = 0; cell < n; ++cell) {
            const auto row = static_cast<std::size_t>(cell);
            EXPECT_EQ(eps[row], cellValue(cell, snapshot, 0, 0)) << "cell " << cell;
            EXPECT_EQ(p[row], cellValue(cell, snapshot, 2, 0)) << "cell " << cell;
            for (int c = 0; c < 3; ++c)
                EXPECT_EQ(U[3 * row + static_cast<std::size_t>(c)], cellValue(cell, snapshot, 1, c))
                    << "cell " << cell;
        }
    }
}

TEST(FieldWriter, RejectsCellsThatAreNotEachCellOnce) {
    const parallel::Communicator comm;
    const fs::path folder = outputFolder(comm, "fields-bad");
    const BoxMesh mesh = boxMesh(2, 2, 2);
    io::FieldWriter writer(comm, (folder / "fields.h5").string(), case_text, mesh.points,
                           mesh.cells);
    // A cell twice on rank 0 (and one missing): every rank must throw, none may hang.
    CellData data = ownedCells(mesh.numCells(), 0, comm.rank(), comm.size());
    if (comm.isRoot() && data.cells.size() > 1)
        data.cells[1] = data.cells[0];
    EXPECT_THROW(writer.write(0, 0.0, data.fields()), InternalError);
    // A missing cell (total short by one) is caught by the count.
    CellData short_data = ownedCells(mesh.numCells(), 0, comm.rank(), comm.size());
    if (comm.isRoot()) {
        short_data.cells.pop_back();
        short_data.eps.pop_back();
        short_data.U.pop_back();
        short_data.p.pop_back();
    }
    EXPECT_THROW(writer.write(1, 0.0, short_data.fields()), InternalError);
}

// ------------------------------------------------------------------------------- XDMF

// Every DataItem "file.h5:/path" must name a dataset of the shape in Dimensions; the temporal
// collection must list `times` in order.
void checkXdmf(const fs::path& xdmf, const std::vector<double>& times,
               std::int64_t data_items_per_step) {
    SCOPED_TRACE(xdmf.string());
    const std::vector<testing::XmlElement> elements = testing::parseXml(readText(xdmf));
    ASSERT_FALSE(elements.empty());
    EXPECT_EQ(elements.front().name, "Xdmf");
    std::vector<double> listed;
    std::int64_t items = 0;
    for (const testing::XmlElement& element : elements) {
        if (element.name == "Grid" && element.attributes.count("CollectionType")) {
            EXPECT_EQ(element.attributes.at("CollectionType"), "Temporal");
        }
        if (element.name == "Time")
            listed.push_back(std::stod(element.attributes.at("Value")));
        if (element.name != "DataItem")
            continue;
        ++items;
        const std::string& where = element.text;
        const std::size_t colon = where.find(':');
        ASSERT_NE(colon, std::string::npos) << where;
        const H5File file((xdmf.parent_path() / where.substr(0, colon)).string());
        ASSERT_TRUE(file.exists(where.substr(colon + 1))) << where;
        std::vector<hsize_t> dims;
        std::istringstream text(element.attributes.at("Dimensions"));
        for (hsize_t d; text >> d;)
            dims.push_back(d);
        EXPECT_EQ(file.shape(where.substr(colon + 1)), dims) << where;
    }
    EXPECT_EQ(listed, times);
    EXPECT_EQ(items, data_items_per_step * static_cast<std::int64_t>(times.size()));
}

TEST(Xdmf, SidecarsAreWellFormedAndPointAtTheData) {
    const parallel::Communicator comm;
    const fs::path folder = outputFolder(comm, "xdmf");
    const BoxMesh mesh = boxMesh(2, 3, 2);
    {
        io::ParticleWriter particles(comm, (folder / "particles.h5").string(), case_text);
        io::FieldWriter fields(comm, (folder / "fields.h5").string(), case_text, mesh.points,
                               mesh.cells);
        EXPECT_EQ(particles.xdmfPath(), (folder / "particles.xdmf").string());
        EXPECT_EQ(fields.xdmfPath(), (folder / "fields.xdmf").string());
        comm.barrier();
        if (comm.isRoot()) { // valid before the first snapshot: an empty collection
            checkXdmf(folder / "particles.xdmf", {}, 10);
            checkXdmf(folder / "fields.xdmf", {}, 5);
        }
        for (int snapshot = 0; snapshot < 3; ++snapshot) {
            const ParticleData data = ownedParticles(snapshot, comm.rank(), comm.size());
            particles.write(snapshot, timeOf(snapshot), data.columns());
            fields.write(
                snapshot, timeOf(snapshot),
                ownedCells(mesh.numCells(), snapshot % 2, comm.rank(), comm.size()).fields());
        }
    }
    comm.barrier();
    if (comm.isRoot()) {
        // 10 per particle step: vertices, geometry, 8 columns; 5 per field step: topology,
        // geometry, 3 fields.
        checkXdmf(folder / "particles.xdmf", {timeOf(0), timeOf(1), timeOf(2)}, 10);
        checkXdmf(folder / "fields.xdmf", {timeOf(0), timeOf(1), timeOf(2)}, 5);
        EXPECT_FALSE(fs::exists(folder / "particles.xdmf.tmp"));
    }
}

} // namespace
} // namespace tubebed
