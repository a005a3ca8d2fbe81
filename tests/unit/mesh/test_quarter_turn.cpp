// The quarter-turn symmetry of the O-grid cross-section (src/mesh/quarter_turn.hpp): found on
// even and odd cores, an orthogonal map, and a split that holds for operators commuting with
// the turn and is refused for one that does not.

#include "mesh/ogrid.hpp"
#include "mesh/quarter_turn.hpp"

#include <gtest/gtest.h>
#include <random>

using namespace tubebed;
using namespace tubebed::mesh;

namespace {

Mesh tube(int core_cells) {
    OGridSpec spec;
    spec.diameter = 0.0254;
    spec.length = 0.01;
    spec.core_cells = core_cells;
    spec.radial_cells = 3;
    spec.axial_layers = 2;
    return buildOGrid(spec);
}

// The first layer's graph Laplacian with face weights |S|: it commutes with the turn exactly
// when the mesh has it.
Eigen::MatrixXd sectionLaplacian(const Mesh& mesh) {
    const auto n = static_cast<Eigen::Index>(mesh.cellsPerLayer());
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    for (GlobalId f = 0; f < mesh.numInternalFaces(); ++f) {
        const auto o = static_cast<Eigen::Index>(mesh.owner()[static_cast<std::size_t>(f)]);
        const auto nb = static_cast<Eigen::Index>(mesh.neighbour()[static_cast<std::size_t>(f)]);
        if (o >= n || nb >= n)
            continue;
        const Real w = mesh.faceAreaVectors()[static_cast<std::size_t>(f)].norm();
        a(o, o) += w;
        a(nb, nb) += w;
        a(o, nb) -= w;
        a(nb, o) -= w;
    }
    return a;
}

} // namespace

// 16 core and 48 ring cells: 16 orbits of four, blocks 16, 16, 32; with a 3 × 3 core the
// centre cell is fixed and joins the even block (9 + 36 = 45 cells: 11 orbits, blocks 12, 11, 22).
TEST(QuarterTurn, IsFoundOnEvenAndOddCores) {
    const Mesh even = tube(4);
    const auto turn = QuarterTurn::find(even);
    ASSERT_TRUE(turn.has_value());
    EXPECT_EQ(turn->cells(), 64);
    EXPECT_EQ(turn->blocks()[0].size, 16);
    EXPECT_EQ(turn->blocks()[1].size, 16);
    EXPECT_EQ(turn->blocks()[2].size, 32);
    const Mesh odd = tube(3);
    const auto odd_turn = QuarterTurn::find(odd);
    ASSERT_TRUE(odd_turn.has_value());
    EXPECT_EQ(odd_turn->cells(), 45);
    EXPECT_EQ(odd_turn->blocks()[0].size, 12);
    EXPECT_EQ(odd_turn->blocks()[1].size, 11);
    EXPECT_EQ(odd_turn->blocks()[2].size, 22);
}

// Q is orthogonal: to and back is the identity (with a scale s: s ∘ Q Qᵀ (s ∘ x) = s² ∘ x) and
// the norm is kept, to round-off (1e-14 of the values' size: a few additions per entry).
TEST(QuarterTurn, MapIsOrthogonal) {
    const Mesh mesh = tube(4);
    const auto turn = QuarterTurn::find(mesh);
    ASSERT_TRUE(turn.has_value());
    const int n = turn->cells(), columns = 3;
    std::mt19937_64 random(5);
    std::uniform_real_distribution<Real> value(-1.0, 1.0), positive(0.5, 2.0);
    std::vector<Real> x(static_cast<std::size_t>(n * columns)), scale(static_cast<std::size_t>(n));
    for (Real& v : x)
        v = value(random);
    for (Real& v : scale)
        v = positive(random);
    std::vector<Real> y(x.size()), back(x.size());
    turn->toSymmetry(x.data(), y.data(), columns);
    Real norm_x = 0, norm_y = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
        norm_x += x[i] * x[i];
        norm_y += y[i] * y[i];
    }
    EXPECT_NEAR(norm_y, norm_x, 1e-14 * norm_x);
    turn->toSymmetry(x.data(), y.data(), columns, scale.data());
    turn->fromSymmetry(y.data(), back.data(), columns, scale.data());
    for (std::size_t i = 0; i < x.size(); ++i) {
        const Real s = scale[i % static_cast<std::size_t>(n)];
        EXPECT_NEAR(back[i], s * s * x[i], 1e-14);
    }
}

// The section's Laplacian splits (its blocks reassemble it: Q diag(B) Qᵀ = A to 1e-12 of max
// |A|); the same matrix with one entry pair changed by 1e-3 of its size no longer commutes with
// the turn and is refused at a tolerance of 1e-10.
TEST(QuarterTurn, SplitsOnlyWhatCommutesWithTheTurn) {
    const Mesh mesh = tube(4);
    const auto turn = QuarterTurn::find(mesh);
    ASSERT_TRUE(turn.has_value());
    const Eigen::MatrixXd a = sectionLaplacian(mesh);
    const auto parts = turn->split(a, 1e-10);
    ASSERT_TRUE(parts.has_value());
    const int n = turn->cells();
    // Q diag(B) Qᵀ column by column: Qᵀ e_j, the blocks, then Q.
    Eigen::MatrixXd rebuilt(n, n);
    for (int j = 0; j < n; ++j) {
        Eigen::VectorXd e = Eigen::VectorXd::Unit(n, j), y(n), z(n), column(n);
        turn->toSymmetry(e.data(), y.data(), 1);
        for (std::size_t b = 0; b < 3; ++b) {
            const QuarterTurn::Block& block = turn->blocks()[b];
            z.segment(block.offset, block.size) = (*parts)[b] * y.segment(block.offset, block.size);
        }
        turn->fromSymmetry(z.data(), column.data(), 1);
        rebuilt.col(j) = column;
    }
    EXPECT_LT((rebuilt - a).cwiseAbs().maxCoeff(), 1e-12 * a.cwiseAbs().maxCoeff());
    Eigen::MatrixXd broken = a;
    const Real change = 1e-3 * a.cwiseAbs().maxCoeff();
    broken(0, 1) += change;
    broken(1, 0) += change;
    EXPECT_FALSE(turn->split(broken, 1e-10).has_value());
}
