// The fluid derivatives the virtual-mass and viscous forces sample (app::fluidDerivatives) on
// the paper's kind of tube mesh, against fields whose derivatives are known exactly:
//  - Poiseuille flow u_z = U (1 − r²/R²): μ∇²u = −4 μ U/R² ẑ everywhere;
//  - a steady strain u = (a x, −a y, 0) advanced from u − Δt c: Du/Dt = c + a² (x, y, 0).
// Checked on the O-grid's core (away from the ring, the wall and the ends) at two resolutions.
// The core's cells are smooth but not square, and its grid lines curve at every resolution, so
// neither operator is exact there: both must converge at second order. Without the faces'
// non-orthogonal part, μ∇²u was 12 % off on the core and did not converge (printed: the
// orthogonal part alone, from the test's own sums). The tube's volume mean of μ∇²u (the wall's
// one-sided gradient) converges at first order.

#include "app/coupled_run.hpp"
#include "slab_tube.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <vector>

namespace tubebed {
namespace {

constexpr Real diameter = 0.0254, length = 0.05;

struct Errors {
    Real core_laplacian = 0; // max relative error of μ∇²u_z, cells of the core away from the ends
    Real core_orthogonal = 0; // the same of the orthogonal part alone
    Real core_material = 0;   // max |Du/Dt − exact| over max |exact|, same cells
    Real mean_laplacian = 0;  // relative error of the volume mean of μ∇²u_z, all cells
};

Errors derivativesOn(int core_cells, int radial_cells, int layers) {
    const parallel::Communicator comm;
    const tests::SlabTube tube(comm, {.diameter = diameter,
                                      .length = length,
                                      .core_cells = core_cells,
                                      .radial_cells = radial_cells,
                                      .axial_layers = layers});
    const fields::LocalMesh& local = tube.local;
    const auto n = static_cast<std::size_t>(local.numLocal());
    const Real radius = diameter / 2, mu = 1e-3, speed = 0.2, strain = 3.0, dt = 1e-3;
    const Vec3 acceleration(0.4, -0.2, 0.7);
    fields::VectorField poiseuille(n), strain_now(n), strain_before(n);
    for (std::size_t c = 0; c < n; ++c) {
        const Vec3& x = local.centre[c];
        const Real r2 = x.x() * x.x() + x.y() * x.y();
        poiseuille[c] = Vec3(0, 0, speed * (1 - r2 / (radius * radius)));
        strain_now[c] = Vec3(strain * x.x(), -strain * x.y(), 0);
        strain_before[c] = strain_now[c] - dt * acceleration;
    }
    fields::VectorField material, laplacian, unused_material, unused_laplacian;
    app::fluidDerivatives(local, poiseuille, poiseuille, dt, mu, false, false, true, nullptr,
                          unused_material, laplacian);
    app::fluidDerivatives(local, strain_now, strain_before, dt, mu, false, true, false, nullptr,
                          material, unused_laplacian);
    const Real exact_laplacian = -4 * mu * speed / (radius * radius);
    // The orthogonal part alone: μ∇²u less each face's μ k·∇u, with the exact gradient.
    std::vector<Real> non_orthogonal(n, 0.0);
    for (std::size_t f = 0; f < local.numFaces(); ++f) {
        const Vec3& xf = local.face_centre[f];
        const Vec3 gradient(-2 * speed * xf.x() / (radius * radius),
                            -2 * speed * xf.y() / (radius * radius), 0);
        const Real part = mu * local.face_correction[f].dot(gradient);
        non_orthogonal[static_cast<std::size_t>(local.face_owner[f])] += part;
        non_orthogonal[static_cast<std::size_t>(local.face_neighbour[f])] -= part;
    }
    // The core: the square block of core_cells² cells of half-width about R/2 on the axis; its
    // inner part, one cell in from the ring, and one layer in from the ends.
    const Real core_half = 0.5 * radius / std::sqrt(2.0) * 0.9;
    const Real layer = length / layers;
    Errors e;
    Real largest_material = 0, volume = 0, integral = 0;
    for (std::size_t c = 0; c < static_cast<std::size_t>(local.numOwned()); ++c) {
        const Vec3& x = local.centre[c];
        volume += local.volume[c];
        integral += laplacian[c].z() * local.volume[c];
        const bool inner = std::abs(x.x()) < core_half && std::abs(x.y()) < core_half &&
                           x.z() > 1.5 * layer && x.z() < length - 1.5 * layer;
        if (!inner)
            continue;
        e.core_laplacian =
            std::max(e.core_laplacian, std::abs(laplacian[c].z() / exact_laplacian - 1));
        const Real orthogonal = laplacian[c].z() - non_orthogonal[c] / local.volume[c];
        e.core_orthogonal = std::max(e.core_orthogonal, std::abs(orthogonal / exact_laplacian - 1));

        const Vec3 exact_material = acceleration + strain * strain * Vec3(x.x(), x.y(), 0);
        largest_material = std::max(largest_material, exact_material.norm());
        e.core_material = std::max(e.core_material, (material[c] - exact_material).norm());
    }
    e.core_material /= largest_material;
    e.mean_laplacian = std::abs(integral / volume / exact_laplacian - 1);
    return e;
}

TEST(FluidDerivatives, ConvergeToTheExactOnesOfPoiseuilleFlowAndAStrain) {
    const Errors coarse = derivativesOn(8, 8, 20);
    const Errors fine = derivativesOn(16, 16, 40);
    std::printf("core, coarse / fine: Du/Dt %.2e / %.2e; mu lap u %.2e / %.2e (its orthogonal "
                "part alone %.3f / %.3f); tube mean of mu lap u %.3f / %.3f\n",
                coarse.core_material, fine.core_material, coarse.core_laplacian,
                fine.core_laplacian, coarse.core_orthogonal, fine.core_orthogonal,
                coarse.mean_laplacian, fine.mean_laplacian);
    // Second order falls fourfold when the cells halve; the bounds leave room for the higher
    // terms at these resolutions.
    EXPECT_LT(coarse.core_material, 1e-4);
    EXPECT_LT(fine.core_material, coarse.core_material / 2.5);
    EXPECT_LT(coarse.core_laplacian, 1e-2);
    EXPECT_LT(fine.core_laplacian, coarse.core_laplacian / 2.5);
    // First order halves.
    EXPECT_LT(fine.mean_laplacian, coarse.mean_laplacian / 1.7);
}

} // namespace
} // namespace tubebed
