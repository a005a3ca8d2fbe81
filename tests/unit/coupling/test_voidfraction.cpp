// Void fraction models and momentum exchange on the tube mesh, on 2 ranks (slab and METIS
// cuts) and on 1: volume conservation with spheres overhanging the wall polygon, overlapping the
// cylinder and the inlet, and straddling the slab cut; identical ε on one rank and on several;
// a lattice of spheres against the analytic ε; centroid's floor failure detected; big_particle's
// clipped volume against a brute-force count; deposit and sample as transposes; the momentum
// balance of the exchange; and the cost on tube-32k.

#include "coupling/exchange.hpp"
#include "coupling/void_fraction.hpp"
#include "mesh/ogrid.hpp"
#include "parallel/halo.hpp"
#include "parallel/partition.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <gtest/gtest.h>
#include <map>
#include <memory>
#include <random>

namespace tubebed::coupling {
namespace {

using parallel::Communicator;

constexpr Real tube_diameter = 0.0254;

mesh::OGridSpec tubeSpec(int core, int radial, int layers, Real length) {
    mesh::OGridSpec spec;
    spec.diameter = tube_diameter;
    spec.length = length;
    spec.core_cells = core;
    spec.radial_cells = radial;
    spec.axial_layers = layers;
    return spec;
}

// 80 cells per layer, 20 layers of 4.5 mm: cells of 2–3 mm across, smaller than the beads.
const mesh::Mesh& tube() {
    static const mesh::Mesh mesh = mesh::buildOGrid(tubeSpec(4, 4, 20, 0.09));
    return mesh;
}

// An n×n×m box of cubes of edge h centred on the z axis (for the lattice test).
mesh::Mesh box(int n, int m, Real h) {
    std::vector<Vec3> points;
    const Real half = 0.5 * n * h;
    for (int k = 0; k <= m; ++k)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i)
                points.emplace_back(i * h - half, j * h - half, k * h);
    auto p = [&](int i, int j, int k) -> GlobalId { return (k * (n + 1) + j) * (n + 1) + i; };
    std::vector<GlobalId> cells;
    for (int k = 0; k < m; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                for (int top = 0; top < 2; ++top)
                    for (const GlobalId v : {p(i, j, k + top), p(i + 1, j, k + top),
                                             p(i + 1, j + 1, k + top), p(i, j + 1, k + top)})
                        cells.push_back(v);
    std::vector<Real> layer_z;
    for (int k = 0; k <= m; ++k)
        layer_z.push_back(k * h);
    return mesh::Mesh(points, cells, static_cast<GlobalId>(n) * n, layer_z);
}

parallel::CsrGraph graphOf(const mesh::Mesh& mesh) {
    parallel::CsrGraph graph;
    graph.offsets = mesh.adjacencyOffsets();
    graph.adjacency = mesh.adjacency();
    return graph;
}

enum class Cut { single, slab, metis };

// One partition of one mesh on one communicator (not movable: the cells point into the plan).
struct RankSetup {
    RankSetup(const mesh::Mesh& m, Communicator c, Cut cut, int depth) : mesh(&m), comm(c) {
        const parallel::CsrGraph graph = graphOf(m);
        if (cut == Cut::metis && comm.size() > 1)
            partition = parallel::partitionMetis(graph, comm.size());
        else
            partition = parallel::partitionSlabs(m.numLayers(), static_cast<int>(m.cellsPerLayer()),
                                                 comm.size());
        plan = parallel::HaloPlan::build(comm, graph, partition, depth);
        cells = std::make_unique<CouplingCells>(m, plan);
    }
    const mesh::Mesh* mesh;
    Communicator comm;
    parallel::Partition partition;
    parallel::HaloPlan plan;
    std::unique_ptr<CouplingCells> cells;
};

struct Sphere {
    GlobalId id;
    Real radius;
    Vec3 centre;
};

// The same spheres on every rank: random ones in the tube and the awkward ones.
std::vector<Sphere> testSpheres() {
    const Real big = 3.0e-3, small = 2.4e-3, wall = 0.5 * tube_diameter, length = 0.09;
    std::vector<Sphere> spheres;
    std::mt19937_64 random(12345);
    std::uniform_real_distribution<Real> unit(0.0, 1.0);
    for (int i = 0; i < 40; ++i) {
        const Real r = i % 2 ? small : big;
        const Real rho = (wall - r) * std::sqrt(unit(random));
        const Real phi = 2 * constants::pi * unit(random);
        spheres.push_back(
            {i, r,
             Vec3(rho * std::cos(phi), rho * std::sin(phi), r + (length - 2 * r) * unit(random))});
    }
    auto at = [&](Real r, Real rho, Real phi, Real z) {
        spheres.push_back({static_cast<GlobalId>(spheres.size()), r,
                           Vec3(rho * std::cos(phi), rho * std::sin(phi), z)});
    };
    at(big, wall - big, 0.17, 0.020);       // touches the cylinder: overhangs the polygon
    at(big, wall - big + 2e-5, 1.1, 0.060); // 20 µm DEM overlap with the cylinder
    // Far through the wall (0.6 mm): quadrature points beyond the polygon and the cylinder.
    at(big, wall - big + 6e-4, 2.6, 0.075);
    at(small, 4e-3, 2.0, 0.045);            // centre on the 2-rank slab cut
    at(big, wall - big, 3.3, 0.045 + 1e-3); // on the wall and across the cut
    at(big, 1e-3, 4.0, big - 1e-5);         // 10 µm overlap with the inlet plane
    at(small, 0.0, 0.0, 0.09 - small);      // touches the outlet plane on the axis
    return spheres;
}

particles::ParticleStore storeFor(const RankSetup& setup, const std::vector<Sphere>& spheres) {
    particles::ParticleStore store;
    for (const Sphere& s : spheres) {
        const GlobalId cell = setup.mesh->locateNearest(s.centre);
        EXPECT_GE(cell, 0) << "sphere " << s.id;
        if (cell < 0 || setup.partition.owner[static_cast<std::size_t>(cell)] != setup.comm.rank())
            continue;
        particles::NewParticle p;
        p.id = s.id;
        p.species = s.radius > 2.7e-3 ? 1 : 2;
        p.radius = s.radius;
        p.mass = 3000 * 4.0 / 3.0 * constants::pi * std::pow(s.radius, 3);
        p.inertia = 0.4 * p.mass * s.radius * s.radius;
        p.position = s.centre;
        store.addOwned(p);
    }
    return store;
}

VoidFractionSettings settingsFor(VoidFractionModelKind model) {
    VoidFractionSettings settings;
    settings.model = model;
    settings.reference_diameter = 6e-3;
    settings.max_particle_radius = 3e-3;
    return settings;
}

int depthFor(const mesh::Mesh& mesh) {
    int depth = 1;
    for (const auto& entry : voidFractionModels().entries())
        depth = std::max(depth, requiredHaloDepth(mesh, settingsFor(entry.value)));
    return depth;
}

// Owned ε by global cell.
std::map<GlobalId, Real> owned(const RankSetup& setup, const std::vector<Real>& eps) {
    std::map<GlobalId, Real> out;
    for (LocalIndex c = 0; c < setup.cells->numOwned(); ++c)
        out[setup.cells->globalOf(c)] = eps[static_cast<std::size_t>(c)];
    return out;
}

struct Result {
    VoidFractionReport report;
    std::vector<Real> eps;
};

Result run(const RankSetup& setup, VoidFractionModelKind model, const std::vector<Sphere>& spheres,
           VoidFractionSettings settings) {
    settings.model = model;
    VoidFraction vf(*setup.cells, setup.comm, settings);
    const particles::ParticleStore store = storeFor(setup, spheres);
    Result result;
    result.eps.assign(static_cast<std::size_t>(setup.cells->numLocal()), 0.0);
    result.report = vf.compute(store, result.eps);
    for (std::size_t i = 0; i < vf.weights().numParticles(); ++i) {
        Real sum = 0;
        for (const Real w : vf.weights().weightsOf(i))
            sum += w;
        EXPECT_NEAR(sum, 1.0, 1e-14) << "weights of particle " << store.id[i]; // ≤ 96 terms
    }
    return result;
}

const char* cutName(Cut cut) {
    return cut == Cut::metis ? "metis" : "slab";
}

TEST(VoidFraction, ConservesVolumeOnEveryPartition) {
    const Communicator world;
    const auto spheres = testSpheres();
    for (const Cut cut : {Cut::slab, Cut::metis}) {
        const RankSetup setup(tube(), world, cut, depthFor(tube()));
        for (const auto& entry : voidFractionModels().entries()) {
            const Result r = run(setup, entry.value, spheres, settingsFor(entry.value));
            if (world.isRoot())
                std::printf("%s, %s, %d ranks: %s\n", std::string(entry.name).c_str(), cutName(cut),
                            world.size(), r.report.format().c_str());
            // 46 spheres summed over ~1600 cells in a different order: 1e-12 is ~5000 ulps.
            EXPECT_NEAR(r.report.relativeDefect(), 0.0, 1e-12) << entry.name;
            if (entry.value != VoidFractionModelKind::big_particle) {
                EXPECT_EQ(r.report.clipped_volume, 0.0) << entry.name;
            } else {
                EXPECT_GT(r.report.clipped_volume, 0.0); // porosity 5 still overfills here
            }
            // Only the filter's ripples may exceed 1, by at most its tolerance (1e-6).
            EXPECT_LT(r.report.max_eps, 1 + 1e-6) << entry.name;
            if (entry.value == VoidFractionModelKind::diffusion) {
                EXPECT_GT(r.report.wall_overhang_volume, 0.0); // the polygon lies inside
                EXPECT_GT(r.report.outside_tube_volume, 0.0);  // the DEM overlaps
            }
            if (entry.value == VoidFractionModelKind::big_particle) {
                EXPECT_GT(r.report.wall_truncated_volume, 0.0);
            }
        }
    }
}

TEST(VoidFraction, SameOnOneRankAsOnSeveral) {
    const Communicator world;
    const Communicator self(MPI_COMM_SELF);
    const auto spheres = testSpheres();
    const int depth = depthFor(tube());
    const RankSetup serial(tube(), self, Cut::single, depth);
    for (const auto& entry : voidFractionModels().entries()) {
        const auto reference =
            owned(serial, run(serial, entry.value, spheres, settingsFor(entry.value)).eps);
        for (const Cut cut : {Cut::slab, Cut::metis}) {
            const RankSetup setup(tube(), world, cut, depth);
            const auto eps =
                owned(setup, run(setup, entry.value, spheres, settingsFor(entry.value)).eps);
            Real worst = 0;
            for (const auto& [cell, value] : eps)
                worst = std::max(worst, std::abs(value - reference.at(cell)));
            worst = world.max(worst);
            if (world.isRoot())
                std::printf("%s, %s: max |eps(%d ranks) - eps(1 rank)| = %.2e\n",
                            std::string(entry.name).c_str(), cutName(cut), world.size(), worst);
            // Only the order of the deposit sums differs (the filter has no reductions).
            EXPECT_LT(worst, 1e-14) << entry.name;
        }
    }
}

TEST(VoidFraction, CentroidBelowFloorIsReported) {
    // Cells of ~30 mm³ against 113 mm³ beads: ε < 0 in every cell holding a centre.
    const Communicator world;
    const RankSetup setup(tube(), world, Cut::slab, depthFor(tube()));
    const auto spheres = testSpheres();
    const Result r = run(setup, VoidFractionModelKind::centroid, spheres,
                         settingsFor(VoidFractionModelKind::centroid));
    EXPECT_GT(r.report.cells_below_floor, 0);
    EXPECT_LT(r.report.min_eps, 0.0);
    std::int64_t listed = 0;
    for (const FloorViolation& v : r.report.below_floor) {
        ASSERT_FALSE(v.particles.empty()) << "cell " << v.cell;
        for (const GlobalId id : v.particles)
            EXPECT_EQ(tube().locateNearest(spheres[static_cast<std::size_t>(id)].centre), v.cell);
        ++listed;
    }
    EXPECT_EQ(world.sum(listed), r.report.cells_below_floor);
    if (world.isRoot())
        std::printf("centroid: %lld cells below the floor, min eps %.3f in cell %lld\n",
                    static_cast<long long>(r.report.cells_below_floor), r.report.min_eps,
                    static_cast<long long>(r.report.min_eps_cell));
}

TEST(VoidFraction, BigParticleReportsTheVolumeItClips) {
    // Porosity 1: the cells whose centres lie inside the bead share its volume and overfill.
    const Communicator world;
    const RankSetup setup(tube(), world, Cut::slab, depthFor(tube()));
    const Sphere bead{0, 3e-3, Vec3(1e-3, 2e-3, 0.045 + 0.5e-3)}; // across the slab cut
    VoidFractionSettings settings = settingsFor(VoidFractionModelKind::big_particle);
    settings.big_particle.porosity = 1;
    const Result r = run(setup, VoidFractionModelKind::big_particle, {bead}, settings);
    // Brute force: every cell centre within R, plus the cell holding the centre.
    const mesh::Mesh& m = tube();
    const GlobalId start = m.locate(bead.centre);
    std::vector<GlobalId> covered;
    for (GlobalId c = 0; c < m.numCells(); ++c)
        if (c == start ||
            (m.cellCentres()[static_cast<std::size_t>(c)] - bead.centre).norm() <= bead.radius)
            covered.push_back(c);
    const Real volume = 4.0 / 3.0 * constants::pi * std::pow(bead.radius, 3);
    const Real share = volume / static_cast<Real>(covered.size());
    Real lost = 0;
    for (const GlobalId c : covered)
        lost += std::max<Real>(0, share - 0.9 * m.cellVolumes()[static_cast<std::size_t>(c)]);
    ASSERT_GT(lost, 0.0);
    EXPECT_NEAR(r.report.clipped_volume, lost, 1e-12 * volume); // same sums, other order
    EXPECT_NEAR(r.report.relativeDefect(), 0.0, 1e-12);
    if (world.isRoot())
        std::printf("big_particle, porosity 1: %zu cells, clipped %.4g of %.4g m3 (%.1f %%)\n",
                    covered.size(), r.report.clipped_volume, volume,
                    100 * r.report.clipped_volume / volume);
}

TEST(VoidFraction, ParticleBeyondTheHaloIsAFaultOnEveryRank) {
    const Communicator world;
    if (world.size() < 2)
        GTEST_SKIP() << "needs a rank boundary";
    // R_s = 9.3 mm reaches the centres of the second layer across the cut: depth 2 needed.
    const RankSetup setup(tube(), world, Cut::slab, 1);
    const Sphere bead{0, 3e-3, Vec3(0, 0, 0.045 - 1e-4)};
    VoidFractionSettings settings = settingsFor(VoidFractionModelKind::big_particle);
    settings.big_particle.porosity = 30;
    EXPECT_THROW(run(setup, VoidFractionModelKind::big_particle, {bead}, settings), Fault);
}

// The diffusion filter on an n×n×m box of cubes of edge h with zero-flux walls, worked out
// independently of the smoother: the field expanded in the box's cosine modes (orthonormal
// cos(πk(i + ½)/N) per axis, eigenvalues λ_k = (4/h²) sin²(πk/2N) of the 7-point Laplacian),
// each mode scaled by gain(λ_x + λ_y + λ_z), and summed back. Cells in the box's order (x fastest).
std::vector<Real> filterOnBox(const std::vector<Real>& field, int n, int m, Real h,
                              const std::function<Real(Real)>& gain) {
    const auto basis = [h](int size) {
        Eigen::MatrixXd phi(size, size);
        Eigen::VectorXd lambda(size);
        for (int k = 0; k < size; ++k) {
            const Real scale = std::sqrt((k == 0 ? 1.0 : 2.0) / size);
            for (int i = 0; i < size; ++i)
                phi(i, k) = scale * std::cos(constants::pi * k * (i + 0.5) / size);
            const Real s = std::sin(constants::pi * k / (2.0 * size));
            lambda[k] = 4 * s * s / (h * h);
        }
        return std::pair{phi, lambda};
    };
    const auto [phi_xy, lambda_xy] = basis(n);
    const auto [phi_z, lambda_z] = basis(m);
    const auto at = [n](int i, int j, int k) {
        return static_cast<std::size_t>((k * n + j) * n + i);
    };
    // One axis at a time: out(.., a, ..) = Σ_b matrix(b, a) in(.., b, ..) (forward: Φᵀ).
    const auto transform = [&](const std::vector<Real>& in, int axis, const Eigen::MatrixXd& phi,
                               bool forward) {
        std::vector<Real> out(in.size(), 0.0);
        for (int k = 0; k < m; ++k)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const int index[3] = {i, j, k};
                    const int size = axis == 2 ? m : n;
                    Real sum = 0;
                    for (int b = 0; b < size; ++b) {
                        int source[3] = {i, j, k};
                        source[axis] = b;
                        const Real entry = forward ? phi(b, index[axis]) : phi(index[axis], b);
                        sum += entry * in[at(source[0], source[1], source[2])];
                    }
                    out[at(i, j, k)] = sum;
                }
        return out;
    };
    std::vector<Real> modes =
        transform(transform(transform(field, 0, phi_xy, true), 1, phi_xy, true), 2, phi_z, true);
    for (int k = 0; k < m; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                modes[at(i, j, k)] *= gain(lambda_xy[i] + lambda_xy[j] + lambda_z[k]);
    return transform(transform(transform(modes, 2, phi_z, false), 1, phi_xy, false), 0, phi_xy,
                     false);
}

TEST(VoidFraction, LatticeGivesTheAnalyticVoidFraction) {
    // Simple cubic lattice, spacing a, spheres of d = 0.75 a: ε = 1 − (π/6)(d/a)³ = 0.7791.
    const Communicator world;
    const Real a = 4e-3, d = 3e-3;
    const int sites = 4, layers = 8;
    const Real analytic = 1 - constants::pi / 6 * std::pow(d / a, 3);
    std::vector<Sphere> lattice;
    for (int k = 0; k < layers; ++k)
        for (int j = 0; j < sites; ++j)
            for (int i = 0; i < sites; ++i)
                lattice.push_back({static_cast<GlobalId>(lattice.size()), 0.5 * d,
                                   Vec3((i + 0.5 - 0.5 * sites) * a, (j + 0.5 - 0.5 * sites) * a,
                                        (k + 0.5) * a)});
    VoidFractionSettings settings = settingsFor(VoidFractionModelKind::centroid);
    settings.reference_diameter = d;
    settings.max_particle_radius = 0.5 * d;
    {
        // One cell per site: every cell holds exactly one sphere.
        const mesh::Mesh m = box(sites, layers, a);
        const RankSetup setup(m, world, Cut::slab, requiredHaloDepth(m, settings));
        const Result r = run(setup, VoidFractionModelKind::centroid, lattice, settings);
        Real worst = 0;
        for (LocalIndex c = 0; c < setup.cells->numOwned(); ++c)
            worst = std::max(worst, std::abs(r.eps[static_cast<std::size_t>(c)] - analytic));
        EXPECT_LT(world.max(worst), 1e-15); // one division per cell
    }
    // Diffusion on 7 cells per 4 sites (never aligned with the lattice): the beat between the
    // two has the wavelength of the box, the hardest long wave for a filter of b = 2–3 d. What
    // the filter leaves of the lattice is worked out here, not measured: the code's own
    // quadrature deposit (its weights, checked above and in ConservesVolumeOnEveryPartition)
    // through the box's exact filter (filterOnBox): the heat kernel's gain e^{−τλ}, implicit
    // Euler's (1 + λτ/s)^{−s}, τ = b²/4. The code's ε must be that to the smoother's tolerance
    // (1e-6 of the field's peak, DiffusionSmoothingSettings), and its error against the
    // analytic ε is then the filter's, whatever it is.
    const int n = 7, m = 14;
    const Real h = sites * a / n;
    const mesh::Mesh box_mesh = box(n, m, h);
    settings.model = VoidFractionModelKind::diffusion;
    struct Variant {
        DiffusionScheme scheme;
        int steps;
        Real bandwidth;
    };
    const Variant variants[] = {{DiffusionScheme::heat_kernel, 1, 2.0},
                                {DiffusionScheme::heat_kernel, 1, 3.0},
                                {DiffusionScheme::implicit_euler, 1, 2.0},
                                {DiffusionScheme::implicit_euler, 3, 3.0}};
    for (const Variant& v : variants) {
        settings.diffusion.scheme = v.scheme;
        settings.diffusion.steps = v.steps;
        settings.diffusion.bandwidth_diameters = v.bandwidth;
        const RankSetup setup(box_mesh, world, Cut::slab, requiredHaloDepth(box_mesh, settings));
        VoidFraction vf(*setup.cells, setup.comm, settings);
        const particles::ParticleStore store = storeFor(setup, lattice);
        std::vector<Real> eps(static_cast<std::size_t>(setup.cells->numLocal()), 0.0);
        const VoidFractionReport report = vf.compute(store, eps);
        EXPECT_NEAR(report.relativeDefect(), 0.0, 1e-12); // as everywhere
        // The raw deposit, solid volume per cell of the box, summed over the ranks.
        std::vector<Real> raw(static_cast<std::size_t>(box_mesh.numCells()), 0.0);
        for (std::size_t i = 0; i < vf.weights().numParticles(); ++i) {
            const auto cells = vf.weights().cellsOf(i);
            const auto weights = vf.weights().weightsOf(i);
            for (std::size_t k = 0; k < cells.size(); ++k)
                raw[static_cast<std::size_t>(setup.cells->globalOf(cells[k]))] +=
                    weights[k] * (4.0 / 3.0 * constants::pi * store.radius[i] * store.radius[i] *
                                  store.radius[i]);
        }
        world.sumInPlace(raw);
        const Real tau = 0.25 * std::pow(v.bandwidth * d, 2);
        const std::vector<Real> filtered = filterOnBox(raw, n, m, h, [&](Real lambda) {
            return v.scheme == DiffusionScheme::heat_kernel
                       ? std::exp(-tau * lambda)
                       : std::pow(1 + lambda * tau / v.steps, -v.steps);
        });
        Real against_filter = 0, code_error = 0, filter_error = 0, peak = 0;
        for (const Real solid : raw)
            peak = std::max(peak, solid / (h * h * h));
        for (LocalIndex c = 0; c < setup.cells->numOwned(); ++c) {
            const auto g = static_cast<std::size_t>(setup.cells->globalOf(c));
            const Real expected = 1 - filtered[g] / (h * h * h);
            against_filter =
                std::max(against_filter, std::abs(eps[static_cast<std::size_t>(c)] - expected));
            code_error =
                std::max(code_error, std::abs(eps[static_cast<std::size_t>(c)] - analytic));
            filter_error = std::max(filter_error, std::abs(expected - analytic));
        }
        against_filter = world.max(against_filter);
        code_error = world.max(code_error);
        filter_error = world.max(filter_error);
        if (world.isRoot())
            std::printf("lattice eps %.4f, diffusion %s, b = %.0f d, %d step(s): max |error| "
                        "%.3e, the exact filter's %.3e; code against the filter %.2e\n",
                        analytic,
                        v.scheme == DiffusionScheme::heat_kernel ? "heat_kernel" : "implicit_euler",
                        v.bandwidth, v.steps, code_error, filter_error, against_filter);
        EXPECT_LT(against_filter, settings.diffusion.tolerance * peak);
    }
}

TEST(VoidFraction, FilterSpreadsAPointByTheBandwidth) {
    // Diffusion over τ = b²/4 with unit diffusivity gives each axis the variance 2τ = b²/2; the
    // 7-point Laplacian on a uniform grid keeps that exact for both schemes (its second moment
    // grows as 2τ, as does the continuum's), so only the walls (12 mm away) and the expansion's
    // tolerance (1e-10 here) separate the measured variance from b²/2.
    const Communicator world;
    const Real h = 1e-3, b = 3e-3;
    const mesh::Mesh m = box(26, 26, h);
    const RankSetup setup(m, world, Cut::slab, 1);
    const GlobalId source = (13 * 26 + 13) * 26 + 13; // cell centred at (0.5, 0.5, 13.5) mm
    const Vec3 centre = m.cellCentres()[static_cast<std::size_t>(source)];
    for (const auto scheme : {DiffusionScheme::heat_kernel, DiffusionScheme::implicit_euler}) {
        DiffusionSmoothingSettings settings;
        settings.bandwidth = b;
        settings.scheme = scheme;
        settings.tolerance = 1e-10;
        const DiffusionSmoother smoother(*setup.cells, settings);
        std::vector<Real> q(static_cast<std::size_t>(setup.cells->numLocal()), 0.0);
        if (const LocalIndex l = setup.cells->localOf(source);
            l >= 0 && l < setup.cells->numOwned())
            q[static_cast<std::size_t>(l)] = 1.0;
        smoother.smoothDeposit(q, 1);
        Real total = 0;
        Vec3 second = Vec3::Zero();
        for (LocalIndex c = 0; c < setup.cells->numOwned(); ++c) {
            const Vec3 d =
                m.cellCentres()[static_cast<std::size_t>(setup.cells->globalOf(c))] - centre;
            total += q[static_cast<std::size_t>(c)];
            second += q[static_cast<std::size_t>(c)] * d.cwiseProduct(d);
        }
        total = world.sum(total);
        second = world.sum(second);
        EXPECT_NEAR(total, 1.0, 1e-13); // conserved to round-off
        // heat_kernel: Gaussian tail, e^-18 at the walls. implicit_euler: the screened-Poisson
        // kernel's tail e^(-2r/b) still holds ~0.4 % of the variance beyond the walls (measured
        // 0.36 %), which the zero-flux wall folds back.
        const Real tolerance = scheme == DiffusionScheme::heat_kernel ? 1e-5 : 5e-3;
        for (int axis = 0; axis < 3; ++axis)
            EXPECT_NEAR(second[axis], 0.5 * b * b, tolerance * 0.5 * b * b)
                << (scheme == DiffusionScheme::heat_kernel ? "heat_kernel" : "implicit_euler");
        if (world.isRoot())
            std::printf("point source, %s (%d products): variance / (b^2/2) = %.6f %.6f %.6f\n",
                        scheme == DiffusionScheme::heat_kernel ? "heat_kernel" : "implicit_euler",
                        smoother.iterationsPerSolve(), second[0] / (0.5 * b * b),
                        second[1] / (0.5 * b * b), second[2] / (0.5 * b * b));
    }
}

// A smooth, non-trivial cell field.
Vec3 flow(const Vec3& x) {
    return Vec3(0.02 * std::sin(200 * x.y()), -0.01 + 0.5 * x.x(), 0.1 + 3 * x.z() * x.z());
}

TEST(Exchange, DepositAndSampleAreTransposes) {
    const Communicator world;
    const RankSetup setup(tube(), world, Cut::metis, depthFor(tube()));
    const auto spheres = testSpheres();
    for (const auto& entry : voidFractionModels().entries()) {
        VoidFraction vf(*setup.cells, world, settingsFor(entry.value));
        const particles::ParticleStore store = storeFor(setup, spheres);
        std::vector<Real> eps(static_cast<std::size_t>(setup.cells->numLocal()));
        vf.compute(store, eps);
        const auto local = static_cast<std::size_t>(setup.cells->numLocal());
        std::vector<Vec3> q(store.numOwned()), deposited(local), field(local),
            sampled(store.numOwned());
        for (std::size_t i = 0; i < q.size(); ++i)
            q[i] = Vec3(1.0 + store.id[i], -0.5 * store.id[i], 2.0);
        for (std::size_t c = 0; c < local; ++c)
            field[c] = flow(tube().cellCentres()[static_cast<std::size_t>(
                setup.cells->globalOf(static_cast<LocalIndex>(c)))]);
        vf.deposit(q, deposited);
        vf.sample(field, sampled);
        Real lhs = 0, rhs = 0, scale = 0;
        for (LocalIndex c = 0; c < setup.cells->numOwned(); ++c)
            lhs += deposited[static_cast<std::size_t>(c)].dot(field[static_cast<std::size_t>(c)]);
        for (std::size_t i = 0; i < q.size(); ++i) {
            rhs += q[i].dot(sampled[i]);
            scale += q[i].norm() * sampled[i].norm();
        }
        lhs = world.sum(lhs);
        rhs = world.sum(rhs);
        scale = world.sum(scale);
        // Exact transposes in exact arithmetic; ~1e4 rounded terms in each sum.
        EXPECT_NEAR(lhs, rhs, 1e-12 * scale) << entry.name;
    }
}

TEST(Exchange, MomentumBalanceToRoundOff) {
    const Communicator world;
    const auto spheres = testSpheres();
    for (const Cut cut : {Cut::slab, Cut::metis})
        for (const auto model :
             {VoidFractionModelKind::diffusion, VoidFractionModelKind::big_particle}) {
            const RankSetup setup(tube(), world, cut, depthFor(tube()));
            VoidFraction vf(*setup.cells, world, settingsFor(model));
            const particles::ParticleStore store = storeFor(setup, spheres);
            const auto local = static_cast<std::size_t>(setup.cells->numLocal());
            std::vector<Real> eps(local);
            vf.compute(store, eps);
            std::vector<Vec3> u(local), dudt(local);
            for (std::size_t c = 0; c < local; ++c) {
                const Vec3& x = tube().cellCentres()[static_cast<std::size_t>(
                    setup.cells->globalOf(static_cast<LocalIndex>(c)))];
                u[c] = flow(x);
                dudt[c] = Vec3(0.1, 0.0, -0.3 * x.z());
            }
            const std::size_t n = store.numOwned();
            std::vector<Real> eps_p(n);
            std::vector<Vec3> u_p(n), dudt_p(n);
            vf.sampleUnfiltered(eps, eps_p);
            vf.sample(u, u_p);
            vf.sample(dudt, dudt_p);
            std::vector<FluidAtParticle> fluid(n);
            std::vector<ParticleState> state(n);
            for (std::size_t i = 0; i < n; ++i) {
                fluid[i].eps = eps_p[i];
                fluid[i].velocity = u_p[i];
                fluid[i].material_acceleration = dudt_p[i];
                fluid[i].density = 1000;
                fluid[i].viscosity = 1e-3;
                state[i].diameter = 2 * store.radius[i];
                state[i].velocity = Vec3(0.01 * store.id[i], 0.0, -0.05);
                state[i].acceleration = Vec3(0.0, 0.2, -1.0);
            }
            ForceSettings settings;
            std::vector<ParticleFluidForce> forces(n);
            fluidForces(settings, fluid, state, forces);
            MomentumSources sources;
            depositMomentumExchange(vf, *setup.cells, forces, state, sources);
            const MomentumBalance balance =
                momentumBalance(world, *setup.cells, forces, state, sources, u);
            if (world.isRoot())
                std::printf("%s, %s: %s\n", std::string(voidFractionModels().name(model)).c_str(),
                            cutName(cut), balance.format().c_str());
            EXPECT_GT(balance.on_particles.norm(), 0.0);
            // Sums of ~50 particle and ~1600 cell terms of similar size.
            EXPECT_LT(balance.relative_imbalance, 1e-12);
        }
}

// The separable form is the exact exp(−τ M⁻¹A) on an extruded mesh; the Chebyshev expansion
// approximates the same operator to its tolerance (1e-12 here), so the two must agree to that
// order on a deposit and a sample, on any partition. The separable path must also be the one
// taken on a tube (a silent fallback would only be slower) and its deposit conserves the total;
// the dense cross-section factor runs split by the section's quarter turn.
TEST(VoidFraction, SeparableKernelIsTheChebyshevOperator) {
    const Communicator world;
    const mesh::Mesh& m = tube(); // 0.09 m: the deposit fills the lower half
    // 2 d of the 6 mm beads (the default) keeps 52 of this 80-cell cross-section's modes, more
    // than half, so the dense factor is applied; 5 d keeps 9, applied as the two factors.
    for (const Real bandwidth : {0.012, 0.030})
        for (const Cut cut : {Cut::slab, Cut::metis}) {
            const RankSetup setup(m, world, cut, 1);
            DiffusionSmoothingSettings settings;
            settings.bandwidth = bandwidth;
            settings.tolerance = 1e-12;
            const DiffusionSmoother separable(*setup.cells, settings);
            settings.separable = false;
            const DiffusionSmoother chebyshev(*setup.cells, settings);
            ASSERT_TRUE(separable.isSeparable());
            ASSERT_FALSE(chebyshev.isSeparable());
            // The dense factor runs in the O-grid's quarter-turn blocks: the split is what the
            // Chebyshev operator checks here.
            EXPECT_EQ(separable.crossSectionSplit(), bandwidth == 0.012);
            const auto local = static_cast<std::size_t>(setup.cells->numLocal());
            const auto owned = static_cast<std::size_t>(setup.cells->numOwned());
            constexpr int k = 3;
            std::vector<Real> a(local * k, 0.0), b, u(local * k, 0.0), v;
            Real total = 0;
            for (std::size_t c = 0; c < owned; ++c) {
                const auto g =
                    static_cast<std::size_t>(setup.cells->globalOf(static_cast<LocalIndex>(c)));
                const Vec3& x = m.cellCentres()[g];
                for (int j = 0; j < k; ++j) {
                    // a deposit in the lower half only (as a bed), a smooth field everywhere
                    a[c * k + j] = x.z() < 0.045 ? std::cos(300 * x.x() + j) + 1.5 : 0.0;
                    u[c * k + j] = std::sin(150 * x.y() + 40 * x.z() + j);
                    total += j == 0 ? a[c * k] : 0.0;
                }
            }
            total = world.sum(total);
            b = a;
            v = u;
            separable.smoothDeposit(a, k);
            chebyshev.smoothDeposit(b, k);
            separable.smoothSample(u, k);
            chebyshev.smoothSample(v, k);
            Real deposit_error = 0, sample_error = 0, deposited = 0, peak = 0;
            for (std::size_t i = 0; i < owned * k; ++i) {
                deposit_error = std::max(deposit_error, std::abs(a[i] - b[i]));
                sample_error = std::max(sample_error, std::abs(u[i] - v[i]));
                peak = std::max(peak, std::abs(b[i]));
                deposited += i % k == 0 ? a[i] : 0.0;
            }
            deposit_error = world.max(deposit_error) / world.max(peak);
            sample_error = world.max(sample_error);
            EXPECT_LT(deposit_error, 1e-9) << "deposit";
            EXPECT_LT(sample_error, 1e-9) << "sample (|u| ≤ 1)";
            EXPECT_NEAR(world.sum(deposited), total, 1e-12 * total);
            if (world.isRoot())
                std::printf("separable (%d of %d cross-section modes) vs Chebyshev (%s): deposit "
                            "%.2e, sample %.2e\n",
                            separable.crossSectionModes(), static_cast<int>(m.cellsPerLayer()),
                            cut == Cut::slab ? "slab" : "metis", deposit_error, sample_error);
        }
}

TEST(VoidFraction, ConservesVolumeOnTube32kAndPrintsItsCost) {
    // tube-32k, 400 beads in the lower 0.12 m: the volume conserved at the paper's mesh, and the
    // wall time of the steps the time loop calls printed (speed is measured in jobs/bench/).
    const Communicator world;
    const mesh::Mesh m = mesh::buildOGrid(tubeSpec(8, 8, 100, 0.45));
    VoidFractionSettings settings = settingsFor(VoidFractionModelKind::diffusion);
    std::vector<Sphere> beads;
    std::mt19937_64 random(7);
    std::uniform_real_distribution<Real> unit(0.0, 1.0);
    for (int i = 0; i < 400; ++i) {
        const Real r = i % 2 ? 2.4e-3 : 3e-3;
        const Real rho = (0.0127 - r) * std::sqrt(unit(random));
        const Real phi = 2 * constants::pi * unit(random);
        beads.push_back(
            {i, r, Vec3(rho * std::cos(phi), rho * std::sin(phi), r + 0.12 * unit(random))});
    }
    for (const auto& entry : voidFractionModels().entries()) {
        settings.model = entry.value;
        const RankSetup setup(m, world, Cut::slab, requiredHaloDepth(m, settings));
        VoidFraction vf(*setup.cells, world, settings);
        const particles::ParticleStore store = storeFor(setup, beads);
        const auto local = static_cast<std::size_t>(setup.cells->numLocal());
        std::vector<Real> eps(local), per_cell(local * 7), fields(local * 12);
        std::vector<Real> per_particle(store.numOwned() * 7, 1.0), sampled(store.numOwned() * 12);
        // Processor time, not wall time: the machine is shared, so wall time mostly measures
        // the other jobs.
        const std::clock_t t0 = std::clock();
        const VoidFractionReport report = vf.compute(store, eps);
        const std::clock_t t1 = std::clock();
        vf.depositInterleaved(per_particle, per_cell, 7);
        const std::clock_t t2 = std::clock();
        vf.sampleInterleaved(fields, sampled, 12);
        const std::clock_t t3 = std::clock();
        auto ms = [](std::clock_t a, std::clock_t b) {
            return 1e3 * static_cast<double>(b - a) / CLOCKS_PER_SEC;
        };
        if (world.isRoot())
            std::printf("tube-32k, %s, %d ranks (halo depth %d, filter %d iterations), CPU time "
                        "per rank: eps %.1f ms, "
                        "deposit 7 comps %.1f ms, sample 12 comps %.1f ms\n",
                        std::string(entry.name).c_str(), world.size(), setup.plan.depth(),
                        vf.smoother() ? vf.smoother()->iterationsPerSolve() : 0, ms(t0, t1),
                        ms(t1, t2), ms(t2, t3));
        EXPECT_NEAR(report.relativeDefect(), 0.0, 1e-12); // as above
    }
}

} // namespace
} // namespace tubebed::coupling
