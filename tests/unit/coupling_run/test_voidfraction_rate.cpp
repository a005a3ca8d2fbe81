// The default ∂ε/∂t of continuity (coupling.void_fraction_rate: flux,
// app::voidFractionRateFromFlux) against the change of the deposited void fraction itself, which it
// must carry: beads moving at constant velocities through the O-grid tube for T, the flux form
// integrated over T (midpoint rule) beside ε(T) − ε(0) from the void fraction model, per cell and
// per layer, on 1 or 2 ranks (slabs), at two resolutions with the same bandwidth.
//
// Why not an instantaneous comparison: the deposit puts each quadrature point's volume into the
// cell that holds it, so ε is piecewise constant in a bead's position and its difference over a
// short time is zero or a jump. Over a travel of several cells the jumps add up to the change,
// and what remains is the snapping of the points at the two ends and the flux's face
// interpolation, both of which shrink with the cells. The beads drift across the section at
// 7-10 % of their rise, as in a bed, which is what the wall cells are sensitive to.

#include "app/coupled_run.hpp"
#include "slab_tube.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <memory>
#include <vector>

namespace tubebed {
namespace {

constexpr Real diameter = 0.0254, length = 0.06;

struct Bead {
    Real radius;
    Vec3 start;
    Vec3 velocity;
};

// Two of each species, apart, off the axis and away from the wall, all rising (the pattern of
// a bed's onset), with some drift across the section.
std::vector<Bead> beads() {
    return {{3.0e-3, Vec3(3.5e-3, 1.0e-3, 0.020), Vec3(8e-3, -6e-3, 0.10)},
            {3.0e-3, Vec3(-4.0e-3, 2.5e-3, 0.024), Vec3(-6e-3, 8e-3, 0.12)},
            {2.4e-3, Vec3(0.5e-3, -5.0e-3, 0.018), Vec3(6e-3, 5e-3, 0.08)},
            {2.4e-3, Vec3(-1.0e-3, -0.5e-3, 0.029), Vec3(-5e-3, -5e-3, 0.11)}};
}

struct Errors {
    Real cell = 0;         // max_c |∫ rate dt − Δε| / max_c |Δε|
    Real layer = 0;        // the same of the layer sums of V_c(…), over the largest layer change
    Real conservation = 0; // |Σ_c V_c ∫ rate dt| over the beads' volume
};

Errors flowThrough(int core_cells, int radial_cells, int layers, int samples) {
    const parallel::Communicator comm;
    coupling::VoidFractionSettings settings; // diffusion over one diameter: the default
    settings.reference_diameter = 6e-3;
    settings.max_particle_radius = 3e-3;
    const tests::SlabTube tube(comm,
                               {.diameter = diameter,
                                .length = length,
                                .core_cells = core_cells,
                                .radial_cells = radial_cells,
                                .axial_layers = layers},
                               &settings);
    const mesh::Mesh& mesh = tube.mesh;
    const parallel::Partition& partition = tube.partition;
    const fields::LocalMesh& local = tube.local;
    const coupling::CouplingCells cells(mesh, tube.plan);
    coupling::VoidFraction void_fraction(cells, comm, settings);
    const auto num_local = static_cast<std::size_t>(local.numLocal());
    const auto owned = static_cast<std::size_t>(local.numOwned());

    const Real duration = 0.09; // about 9 mm of rise: three layers of the coarse mesh
    const std::vector<Bead> all = beads();
    particles::ParticleStore store;
    const auto placeAt = [&](Real t) {
        store = particles::ParticleStore();
        for (std::size_t b = 0; b < all.size(); ++b) {
            particles::NewParticle p;
            p.id = static_cast<GlobalId>(b);
            p.species = all[b].radius > 2.7e-3 ? 1 : 2;
            p.radius = all[b].radius;
            p.mass = 3000 * 4.0 / 3.0 * constants::pi * std::pow(p.radius, 3);
            p.inertia = 0.4 * p.mass * p.radius * p.radius;
            p.position = all[b].start + t * all[b].velocity;
            p.velocity = all[b].velocity;
            const GlobalId cell = mesh.locateNearest(p.position);
            if (partition.owner[static_cast<std::size_t>(cell)] == comm.rank())
                store.addOwned(p);
        }
    };
    std::vector<Real> eps(num_local), eps_start(num_local), rate(num_local), integral(owned, 0.0);
    placeAt(0);
    void_fraction.compute(store, eps);
    eps_start = eps;
    const Real dt = duration / samples;
    for (int k = 0; k < samples; ++k) {
        placeAt((k + 0.5) * dt);
        void_fraction.compute(store, eps);
        app::voidFractionRateFromFlux(local, void_fraction, store, rate);
        for (std::size_t c = 0; c < owned; ++c)
            integral[c] += rate[c] * dt;
    }
    placeAt(duration);
    void_fraction.compute(store, eps);

    const Real layer_height = length / layers;
    std::vector<Real> layer_error(static_cast<std::size_t>(layers), 0.0),
        layer_change(static_cast<std::size_t>(layers), 0.0);
    Real largest_cell_error = 0, largest_cell_change = 0, net = 0;
    for (std::size_t c = 0; c < owned; ++c) {
        const Real change = eps[c] - eps_start[c];
        largest_cell_error = std::max(largest_cell_error, std::abs(integral[c] - change));
        largest_cell_change = std::max(largest_cell_change, std::abs(change));
        const auto layer = static_cast<std::size_t>(local.centre[c].z() / layer_height);
        layer_error[layer] += local.volume[c] * (integral[c] - change);
        layer_change[layer] += local.volume[c] * change;
        net += local.volume[c] * integral[c];
    }
    comm.sumInPlace(layer_error);
    comm.sumInPlace(layer_change);
    Real bead_volume = 0;
    for (const Bead& b : all)
        bead_volume += 4.0 / 3.0 * constants::pi * std::pow(b.radius, 3);
    Errors e;
    e.cell = comm.max(largest_cell_error) / comm.max(largest_cell_change);
    Real largest_layer_error = 0, largest_layer_change = 0;
    for (std::size_t k = 0; k < layer_error.size(); ++k) {
        largest_layer_error = std::max(largest_layer_error, std::abs(layer_error[k]));
        largest_layer_change = std::max(largest_layer_change, std::abs(layer_change[k]));
    }
    e.layer = largest_layer_error / largest_layer_change;
    e.conservation = std::abs(comm.sum(net)) / bead_volume;
    return e;
}

TEST(VoidFractionRate, TheFluxFormCarriesTheDepositedChangeOfRisingBeads) {
    const Errors coarse = flowThrough(4, 4, 20, 360);
    const Errors fine = flowThrough(8, 8, 40, 720);
    std::printf("flux-form rate integrated over 0.09 s against the deposited change, coarse / "
                "fine: cells %.4f / %.4f, layers %.4f / %.4f, net %.1e / %.1e\n",
                coarse.cell, fine.cell, coarse.layer, fine.layer, coarse.conservation,
                fine.conservation);
    // No solid flux leaves the tube: the net change is round-off (measured below 2e-15).
    EXPECT_LT(coarse.conservation, 1e-12);
    EXPECT_LT(fine.conservation, 1e-12);
    // What remains is the snapping of the quadrature points at the two ends (the flux spreads
    // a cell's content over the cell, the deposit puts it in the cell) and the face
    // interpolation, both of which shrink with the cells while the cells are wider than the
    // points' spacing (about 1 mm). Measured: cells 9.2 % → 4.7 % (first order, its largest
    // errors where the O-grid's core meets its ring), layers 6.6 % → 2.1 %; on 16 × 16 cells
    // and 80 layers, 2.1 % and 1.5 %. Filtering the flux before its divergence, as the code
    // did, gave 13.5 % → 34 % → 77 % on the cells, growing in the wall cells, which gained
    // what the filtered flux carried towards the wall.
    EXPECT_LT(fine.cell, 0.06);
    EXPECT_LT(fine.cell, coarse.cell / 1.7);
    EXPECT_LT(fine.layer, 0.03);
    EXPECT_LT(fine.layer, coarse.layer / 2.5);
}

} // namespace
} // namespace tubebed
