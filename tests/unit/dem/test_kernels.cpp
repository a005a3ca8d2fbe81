// Contact kernels alone (Hertz force, damping sign, Mindlin spring, Coulomb cap, history
// rotation), the registry and the time-step check.

#include "collision.hpp"
#include "core/error.hpp"
#include "dem/contact/hertz_mindlin.hpp"
#include "dem/contact/hertz_mindlin_block.hpp"
#include "dem/contact_registry.hpp"
#include "dem/dem_system.hpp"
#include "dem/timestep.hpp"
#include "dem_test_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace tubebed {
namespace {

using dem::HertzMindlin;
using dem::PairKinematics;
using dem::PairMaterial;

dem::ContactForce forceOf(const PairKinematics& k, const PairMaterial& m, Real dt, Vec3& shear) {
    return HertzMindlin::force(k, HertzMindlin::constants(m, k.effective_radius, k.effective_mass),
                               dt, shear);
}

PairMaterial aluminaPair(Real restitution, Real friction) {
    return dem::combineMaterials(3e11, 0.21, 3e11, 0.21, restitution, friction, 0);
}

TEST(DemKernel, HertzForceOfAStaticOverlapIsTheHertzLaw) {
    const PairMaterial m = aluminaPair(0.5, 0.5);
    PairKinematics k;
    k.overlap = 2e-6;
    k.effective_radius = 1.5e-3;
    k.effective_mass = 2e-4;
    Vec3 shear = Vec3::Zero();
    const auto f = forceOf(k, m, 1e-6, shear);
    const Real expected =
        4.0 / 3.0 * m.effective_youngs * std::sqrt(k.effective_radius) * std::pow(k.overlap, 1.5);
    // Same formula evaluated in another order: round-off only.
    EXPECT_NEAR(f.normal.z(), expected, 1e-12 * expected);
    EXPECT_EQ(f.tangential, Vec3::Zero());
    // Y* for two equal materials is E/(2(1-ν²)), G* is G/(2(2−ν)) = E/(4(2−ν)(1+ν)): the
    // Mindlin stiffness 8G*√(R*δ) rests on it, and gross sliding, which most tests see, does not.
    EXPECT_NEAR(m.effective_youngs, 3e11 / (2 * (1 - 0.21 * 0.21)), 1e-3);
    EXPECT_NEAR(m.effective_shear, 3e11 / (4 * (2 - 0.21) * (1 + 0.21)), 1e-3);
    EXPECT_NEAR(HertzMindlin::constants(m, k.effective_radius, k.effective_mass).stiffness_t,
                8 * 3e11 / (4 * (2 - 0.21) * (1 + 0.21)) * std::sqrt(k.effective_radius),
                1e-12 * 8 * 3e11 * std::sqrt(k.effective_radius));
}

TEST(DemKernel, DampingResistsApproachAndSeparation) {
    const PairMaterial m = aluminaPair(0.5, 0.5);
    PairKinematics k;
    k.overlap = 2e-6;
    k.effective_radius = 1.5e-3;
    k.effective_mass = 2e-4;
    Vec3 shear = Vec3::Zero();
    const Real elastic = forceOf(k, m, 1e-6, shear).normal.z();
    k.relative_velocity = Vec3(0, 0, -0.5); // approaching
    const Real approaching = forceOf(k, m, 1e-6, shear).normal.z();
    k.relative_velocity = Vec3(0, 0, 0.5);
    const Real separating = forceOf(k, m, 1e-6, shear).normal.z();
    EXPECT_GT(approaching, elastic);
    EXPECT_LT(separating, elastic);
    // Symmetric in v_n: the damping is linear in the normal velocity (round-off only).
    EXPECT_NEAR(approaching - elastic, elastic - separating, 1e-9 * elastic);
}

TEST(DemKernel, MindlinSpringBelowTheCoulombLimitAndTheCapAbove) {
    const PairMaterial m = aluminaPair(1.0, 0.5); // e = 1: no damping, pure springs
    PairKinematics k;
    k.overlap = 2e-6;
    k.effective_radius = 1.5e-3;
    k.effective_mass = 2e-4;
    const Real dt = 1e-6;
    const Real k_t = 8 * m.effective_shear * std::sqrt(k.effective_radius * k.overlap);
    // A small tangential velocity: the spring stretches by v_t dt and F_t = −k_t δ_t.
    k.relative_velocity = Vec3(1e-4, 0, 0);
    Vec3 shear = Vec3::Zero();
    auto f = forceOf(k, m, dt, shear);
    EXPECT_FALSE(f.sliding);
    EXPECT_NEAR(shear.x(), 1e-10, 1e-24);
    EXPECT_NEAR(f.tangential.x(), -k_t * 1e-10, 1e-12 * k_t * 1e-10);
    // A large one: the force is capped at μ F_n and the spring shortened to carry just that.
    k.relative_velocity = Vec3(0, 50, 0);
    shear = Vec3::Zero();
    f = forceOf(k, m, dt, shear);
    const Real f_n = f.normal.norm();
    EXPECT_TRUE(f.sliding);
    EXPECT_NEAR(f.tangential.norm(), 0.5 * f_n, 1e-12 * f_n);
    EXPECT_LT(f.tangential.y(), 0);
    EXPECT_NEAR(shear.norm(), 0.5 * f_n / k_t, 1e-12 * shear.norm());
}

TEST(DemKernel, HistoryIsRotatedIntoTheTangentPlaneKeepingItsLength) {
    Vec3 shear(1e-7, 0, 0);
    const Vec3 normal = Vec3(0.1, 0, 1).normalized();
    HertzMindlin::rotateIntoTangentPlane(shear, normal);
    EXPECT_NEAR(shear.dot(normal), 0, 1e-22);
    EXPECT_NEAR(shear.norm(), 1e-7, 1e-21);
}

// The pair loop runs the block kernel; it must give each pair exactly what the scalar kernel
// gives it, so that the two stay one law (the walls and these tests use the scalar one) and a
// pair computed on two ranks, in different places of their blocks, agrees to the bit. The pairs
// cover new contacts (no history), sticking and sliding ones, histories turned by small and
// large angles, and the two exact cases the scalar kernel leaves early: a history already in
// the tangent plane and one along the normal. 200 pairs: three full blocks and a part one.
TEST(DemKernel, BlockKernelGivesEachPairTheScalarKernelsResultBitForBit) {
    const PairMaterial m = dem::combineMaterials(3e11, 0.21, 7.1e10, 0.34, 0.5, 0.5, 0);
    std::mt19937_64 rng(12);
    std::uniform_real_distribution<Real> unit(-1, 1);
    const auto randomVec = [&](Real scale) {
        return Vec3(scale * unit(rng), scale * unit(rng), scale * unit(rng));
    };
    const Real dt = 1e-6;
    constexpr std::size_t count = 200;
    struct Case {
        Vec3 separation, velocity_a, velocity_b, omega_a, omega_b, shear;
        Real radius_a, radius_b;
        dem::PairConstants constants;
    };
    std::vector<Case> cases(count);
    int sliding = 0, sticking = 0;
    for (std::size_t p = 0; p < count; ++p) {
        Case& c = cases[p];
        c.radius_a = p % 2 ? 3e-3 : 2.4e-3;
        c.radius_b = p % 3 ? 2.4e-3 : 3e-3;
        const Real overlap = 1e-6 * (1 + 9 * (0.5 + 0.5 * unit(rng)));
        const Vec3 normal =
            p % 7 == 0 ? Vec3::UnitZ() : Vec3(unit(rng), unit(rng), unit(rng)).normalized();
        c.separation = (c.radius_a + c.radius_b - overlap) * normal;
        const Real tangential_speed = p % 3 == 0 ? 1.0 : 1e-4;
        c.velocity_a = randomVec(tangential_speed);
        c.velocity_b = randomVec(tangential_speed);
        c.omega_a = randomVec(10);
        c.omega_b = randomVec(10);
        switch (p % 5) {
        case 0:
            c.shear = Vec3::Zero();
            break;
        case 1:
            c.shear = randomVec(1e-7);
            break; // far off the plane: the exact rescale
        case 2: {  // nearly in it: the series
            c.shear = randomVec(1e-7);
            c.shear -= c.shear.dot(normal) * normal;
            c.shear += 1e-12 * normal;
            break;
        }
        case 3:
            c.shear = p % 7 == 0 ? Vec3(1e-7, -2e-7, 0) : randomVec(1e-8);
            break;
        default:
            c.shear = p % 7 == 0 ? Vec3(0, 0, 3e-8) : randomVec(1e-6);
            break;
        }
        const Real reduced_radius = c.radius_a * c.radius_b / (c.radius_a + c.radius_b);
        c.constants = HertzMindlin::constants(m, reduced_radius, 1e-4);
    }
    dem::ContactBlock block;
    const auto fill = [&](std::size_t q, const Case& c) {
        for (int k = 0; k < 3; ++k) {
            block.separation[k][q] = c.separation[k];
            block.velocity_difference[k][q] = c.velocity_a[k] - c.velocity_b[k];
            block.omega_a[k][q] = c.omega_a[k];
            block.omega_b[k][q] = c.omega_b[k];
        }
        block.distance_squared[q] = c.separation.squaredNorm();
        block.radius_a[q] = c.radius_a;
        block.radius_b[q] = c.radius_b;
        block.setLaw(q, c.constants, c.shear);
    };
    const auto expectScalarResult = [&](std::size_t q, const Case& c, std::size_t p,
                                        bool with_ratio) {
        // The pair loop's scalar path (DemSystem::computeForcesWith before the blocks).
        const Real distance = std::sqrt(c.separation.squaredNorm());
        const Vec3 normal = c.separation * (1 / distance);
        const Real overlap = c.radius_a + c.radius_b - distance;
        const Real arm_a = c.radius_a - 0.5 * overlap;
        const Real arm_b = c.radius_b - 0.5 * overlap;
        PairKinematics k;
        k.overlap = overlap;
        k.normal = normal;
        k.relative_velocity =
            c.velocity_a - c.velocity_b - (arm_a * c.omega_a + arm_b * c.omega_b).cross(normal);
        Vec3 shear = c.shear;
        const dem::ContactForce f = HertzMindlin::force(k, c.constants, dt, shear);
        const Vec3 force = f.normal + f.tangential;
        const Vec3 lever = normal.cross(f.tangential);
        (f.sliding ? sliding : sticking) += 1;
        for (int d = 0; d < 3; ++d) {
            EXPECT_EQ(block.force[d][q], force[d]) << "pair " << p << ", axis " << d;
            EXPECT_EQ(block.lever[d][q], lever[d]) << "pair " << p << ", axis " << d;
            EXPECT_EQ(block.shear[d][q], shear[d]) << "pair " << p << ", axis " << d;
        }
        EXPECT_EQ(block.overlap[q], overlap);
        if (with_ratio) {
            EXPECT_EQ(block.overlap_ratio[q], overlap / std::min(c.radius_a, c.radius_b));
        }
    };
    // Each pair its own constants and radii, from the block's columns.
    for (std::size_t first = 0; first < count; first += dem::ContactBlock::capacity) {
        const std::size_t n = std::min(dem::ContactBlock::capacity, count - first);
        for (std::size_t q = 0; q < n; ++q)
            fill(q, cases[first + q]);
        dem::hertzMindlinBlock(block, n, dt);
        for (std::size_t q = 0; q < n; ++q)
            expectScalarResult(q, cases[first + q], first + q, true);
    }
    // One pair of species a block, the constants and radii given once (the pair loop's path when
    // every particle has its species' radius and mass): the cases of each pair of radii in turn,
    // the block's own columns for them poisoned.
    const auto casesOf = [&cases](Real radius_a, Real radius_b) {
        std::vector<std::size_t> of_this_pair;
        for (std::size_t p = 0; p < cases.size(); ++p)
            if (cases[p].radius_a == radius_a && cases[p].radius_b == radius_b)
                of_this_pair.push_back(p);
        return of_this_pair;
    };
    int shared_blocks = 0;
    for (const Real radius_a : {2.4e-3, 3e-3})
        for (const Real radius_b : {2.4e-3, 3e-3}) {
            const std::vector<std::size_t> of_this_pair = casesOf(radius_a, radius_b);
            ASSERT_FALSE(of_this_pair.empty());
            const dem::PairConstants constants = cases[of_this_pair.front()].constants;
            const std::size_t n = std::min(dem::ContactBlock::capacity, of_this_pair.size());
            for (std::size_t q = 0; q < n; ++q) {
                fill(q, cases[of_this_pair[q]]);
                block.radius_a[q] = block.radius_b[q] = std::numeric_limits<Real>::quiet_NaN();
                block.setLaw(q, dem::PairConstants{}, cases[of_this_pair[q]].shear);
            }
            dem::hertzMindlinBlock(block, n, dt, constants, radius_a, radius_b);
            for (std::size_t q = 0; q < n; ++q)
                expectScalarResult(q, cases[of_this_pair[q]], of_this_pair[q], false);
            ++shared_blocks;
        }
    EXPECT_EQ(shared_blocks, 4);
    // In place: the shear in columns of the caller's, one species pair a block, every third
    // entry apart (not filled: its inputs NaN) and left alone, with a zero result.
    for (const Real radius_a : {2.4e-3, 3e-3})
        for (const Real radius_b : {2.4e-3, 3e-3}) {
            const std::vector<std::size_t> of_this_pair = casesOf(radius_a, radius_b);
            const dem::PairConstants constants = cases[of_this_pair.front()].constants;
            const std::size_t n = std::min(dem::ContactBlock::capacity, of_this_pair.size());
            std::vector<Real> shear_columns[3];
            for (std::size_t q = 0; q < n; ++q) {
                fill(q, cases[of_this_pair[q]]);
                block.touching[q] = q % 3 == 2 ? 0 : 1;
                if (!block.touching[q]) {
                    block.distance_squared[q] = std::numeric_limits<Real>::quiet_NaN();
                    block.velocity_difference[0][q] = std::numeric_limits<Real>::quiet_NaN();
                }
                for (int k = 0; k < 3; ++k) {
                    shear_columns[k].push_back(cases[of_this_pair[q]].shear[k]);
                    block.shear[k][q] = std::numeric_limits<Real>::quiet_NaN();
                }
            }
            Real* const shear[3] = {shear_columns[0].data(), shear_columns[1].data(),
                                    shear_columns[2].data()};
            const Real largest =
                dem::hertzMindlinBlockInPlace(block, n, dt, constants, radius_a, radius_b, shear);
            Real expected_largest = 0;
            for (std::size_t q = 0; q < n; ++q) {
                const Case& c = cases[of_this_pair[q]];
                if (!block.touching[q]) {
                    for (int d = 0; d < 3; ++d) {
                        EXPECT_EQ(shear_columns[d][q], c.shear[d]) << "apart entry " << q;
                        EXPECT_EQ(block.force[d][q], 0.0);
                        EXPECT_EQ(block.lever[d][q], 0.0);
                    }
                    EXPECT_EQ(block.overlap[q], 0.0);
                    continue;
                }
                for (int d = 0; d < 3; ++d)
                    block.shear[d][q] = shear_columns[d][q]; // where expectScalarResult looks
                expectScalarResult(q, c, of_this_pair[q], false);
                expected_largest = std::max(expected_largest, block.overlap[q]);
            }
            EXPECT_GT(expected_largest, 0.0);
            EXPECT_EQ(largest, expected_largest);
        }
    // Both branches of the Coulomb limit were taken.
    EXPECT_GT(sliding, 10);
    EXPECT_GT(sticking, 20);
}

// Likewise for contacts with the walls, with the wall loop's kinematics: the tube wall's
// normal in any direction of the cross-section, and the bottom and top walls' along ±z.
TEST(DemKernel, WallBlockKernelGivesEachContactTheScalarKernelsResultBitForBit) {
    const PairMaterial m = dem::combineMaterials(3e11, 0.21, 3e11, 0.21, 0.5, 0.5, 0);
    std::mt19937_64 rng(13);
    std::uniform_real_distribution<Real> unit(-1, 1);
    const auto randomVec = [&](Real scale) {
        return Vec3(scale * unit(rng), scale * unit(rng), scale * unit(rng));
    };
    const Real dt = 1e-6;
    constexpr std::size_t count = 150;
    dem::WallContactBlock block;
    int sliding = 0, sticking = 0;
    for (std::size_t first = 0; first < count; first += dem::WallContactBlock::capacity) {
        const std::size_t n = std::min(dem::WallContactBlock::capacity, count - first);
        struct Contact {
            Vec3 normal, velocity, omega, shear;
            Real overlap, radius;
            dem::PairConstants constants;
        };
        std::vector<Contact> contacts(n);
        for (std::size_t q = 0; q < n; ++q) {
            Contact& c = contacts[q];
            const std::size_t p = first + q;
            const Real angle = 3.14159 * unit(rng);
            c.normal = p % 3 == 0   ? Vec3(-std::cos(angle), -std::sin(angle), 0)
                       : p % 3 == 1 ? Vec3(0, 0, 1)
                                    : Vec3(0, 0, -1);
            c.radius = p % 2 ? 3e-3 : 2.4e-3;
            c.overlap = 1e-6 * (1 + 9 * (0.5 + 0.5 * unit(rng)));
            c.velocity = randomVec(p % 2 == 0 ? 1.0 : 1e-4);
            c.omega = randomVec(10);
            c.shear = p % 5 == 0 ? Vec3::Zero() : randomVec(p % 5 == 1 ? 1e-5 : 1e-8);
            c.constants = HertzMindlin::constants(m, c.radius, 1e-4);
            // The tube's normal as the wall loop gives it: (−x, −y, 0) and ρ, at a centre
            // x = ρ (cos, sin) of the angle; the bottom's and top's over 1.
            const Real rho = 0.0127 - c.radius + c.overlap;
            const Vec3 unscaled =
                p % 3 == 0 ? Vec3(-rho * std::cos(angle), -rho * std::sin(angle), 0) : c.normal;
            const Real length =
                p % 3 == 0 ? std::sqrt(unscaled.x() * unscaled.x() + unscaled.y() * unscaled.y())
                           : 1;
            c.normal = unscaled / length;
            for (int k = 0; k < 3; ++k) {
                block.normal[k][q] = unscaled[k];
                block.velocity[k][q] = c.velocity[k];
                block.omega[k][q] = c.omega[k];
            }
            block.normal_length[q] = length;
            block.overlap[q] = c.overlap;
            block.radius[q] = c.radius;
            block.setLaw(q, c.constants, c.shear);
        }
        // The wall loop's scalar path (DemSystem::computeForcesWith with a rolling law) for
        // contact c in entry q of b.
        const auto expectScalarResult = [&](const dem::WallContactBlock& b, std::size_t q,
                                            const Contact& c, std::size_t p) {
            const Real arm = c.radius - 0.5 * c.overlap;
            PairKinematics k;
            k.overlap = c.overlap;
            k.normal = c.normal;
            k.relative_velocity = c.velocity - arm * c.omega.cross(c.normal);
            Vec3 shear = c.shear;
            const dem::ContactForce f = HertzMindlin::force(k, c.constants, dt, shear);
            const Vec3 force = f.normal + f.tangential;
            const Vec3 torque = -arm * c.normal.cross(f.tangential);
            (f.sliding ? sliding : sticking) += 1;
            for (int d = 0; d < 3; ++d) {
                EXPECT_EQ(b.force[d][q], force[d]) << "contact " << p << ", axis " << d;
                EXPECT_EQ(b.torque[d][q], torque[d]) << "contact " << p << ", axis " << d;
                EXPECT_EQ(b.shear[d][q], shear[d]) << "contact " << p << ", axis " << d;
            }
            EXPECT_EQ(b.force_magnitude[q], force.norm());
        };
        // One species a block, its constants and radius given once (the wall pass's path when
        // every particle has its species' radius and mass), the block's own columns for them
        // poisoned; filled before the block above runs, from its inputs.
        dem::WallContactBlock by_radius[2];
        std::vector<std::size_t> of_radius[2];
        const Real radii[2] = {2.4e-3, 3e-3};
        for (std::size_t q = 0; q < n; ++q) {
            const int r = contacts[q].radius == radii[0] ? 0 : 1;
            dem::WallContactBlock& b = by_radius[r];
            const std::size_t e = of_radius[r].size();
            for (int k = 0; k < 3; ++k) {
                b.normal[k][e] = block.normal[k][q];
                b.velocity[k][e] = block.velocity[k][q];
                b.omega[k][e] = block.omega[k][q];
            }
            b.normal_length[e] = block.normal_length[q];
            b.overlap[e] = block.overlap[q];
            b.radius[e] = std::numeric_limits<Real>::quiet_NaN();
            b.setLaw(e, dem::PairConstants{}, contacts[q].shear);
            of_radius[r].push_back(q);
        }
        dem::hertzMindlinWallBlock(block, n, dt);
        for (std::size_t q = 0; q < n; ++q)
            expectScalarResult(block, q, contacts[q], first + q);
        for (int r = 0; r < 2; ++r) {
            ASSERT_FALSE(of_radius[r].empty());
            dem::hertzMindlinWallBlock(by_radius[r], of_radius[r].size(), dt,
                                       contacts[of_radius[r].front()].constants, radii[r]);
            for (std::size_t e = 0; e < of_radius[r].size(); ++e)
                expectScalarResult(by_radius[r], e, contacts[of_radius[r][e]],
                                   first + of_radius[r][e]);
        }
    }
    EXPECT_GT(sliding, 10);
    EXPECT_GT(sticking, 10);
}

TEST(DemRegistry, KnowsItsLawsAndListsThemForUnknownNames) {
    EXPECT_NO_THROW(dem::makeContactLaw("hertz_mindlin"));
    EXPECT_NO_THROW(dem::makeRollingLaw("constant_torque"));
    try {
        dem::makeContactLaw("hooke");
        FAIL() << "an unknown law must be refused";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("hertz_mindlin"), std::string::npos);
    }
}

TEST(DemTimeStep, HertzAndRayleighTimesOfThePaperBeads) {
    dem::DemSettings s = testing::paperSettings(0.5, 0.5);
    s.time_step = 1e-6;
    const auto report = dem::timeStepReport(s);
    // By hand from docs/models.md 3.3 (alumina, E = 300 GPa, ν = 0.21, ρ = 3690 kg/m³, d = 6 mm,
    // v = 1 m/s): T_H = 2.87 (m*²/(R* Y*² v))^{1/5} ≈ 1.2e-5 s; the Rayleigh times 1.8e-6 s
    // (alumina) and 2.6e-6 s (aluminum): agree to the digits quoted.
    EXPECT_NEAR(report.entries[0].hertz_time, 1.2e-5, 0.05e-5);
    EXPECT_NEAR(report.rayleigh_times[0], 1.8e-6, 0.05e-6);
    EXPECT_NEAR(report.rayleigh_times[1], 2.6e-6, 0.05e-6);
    std::printf("%s\n", report.format().c_str());
}

TEST(DemTimeStep, RefusesALongStepUnlessAccepted) {
    dem::DemSettings s = testing::paperSettings(0.5, 0.5);
    s.time_step = 1e-5; // the paper's step: 80 % of the shortest Hertz time here
    try {
        dem::checkTimeStep(s);
        FAIL() << "1e-5 s must be refused at the real moduli";
    } catch (const InputError& e) {
        const std::string text = e.what();
        EXPECT_NE(text.find("largest allowed step"), std::string::npos) << text;
    }
    s.accept_long_time_step = true;
    EXPECT_NO_THROW(dem::checkTimeStep(s));
}

TEST(DemRebuild, ChecksAgainWhileNoParticleCanHaveCrossedHalfTheSkin) {
    const Real skin = 5e-4, dt = 1e-6;
    // Beyond half the skin: rebuild now.
    EXPECT_EQ(dem::subStepsWithoutRebuildCheck({2.6e-4, 0.0}, skin, dt, 50), 0);
    // 50 µm left at 2 × 1 m/s + 0.05 m/s: 24 sub-steps of 2.05 µm (the 25th could cross it).
    EXPECT_EQ(dem::subStepsWithoutRebuildCheck({2.0e-4, 1.0}, skin, dt, 50), 24);
    const Real moved = 24 * (2 * 1.0 + 0.05) * dt;
    EXPECT_LE(2.0e-4 + moved, 0.5 * skin);
    EXPECT_GT(2.0e-4 + moved + (2 * 1.0 + 0.05) * dt, 0.5 * skin);
    // A bed at rest is still checked every `most` sub-steps.
    EXPECT_EQ(dem::subStepsWithoutRebuildCheck({0.0, 0.0}, skin, dt, 50), 50);
    // A non-finite displacement is never taken for a safe one.
    EXPECT_EQ(dem::subStepsWithoutRebuildCheck({std::nan(""), 0.0}, skin, dt, 50), 0);
}

TEST(DemRebuild, TheScheduleSkipsTheChecksTheMotionAllowsAndRebuildsAtTheLimit) {
    const Real skin = 5e-4, dt = 1e-6;
    dem::RebuildSchedule schedule;
    ASSERT_TRUE(schedule.checkDue()); // the first sub-step always checks
    EXPECT_FALSE(schedule.rebuildAfter({2.0e-4, 1.0}, skin, dt));
    // The 24 sub-steps that subStepsWithoutRebuildCheck allows pass without a check.
    for (int sub = 0; sub < 24; ++sub)
        EXPECT_FALSE(schedule.checkDue()) << "sub-step " << sub;
    ASSERT_TRUE(schedule.checkDue());
    EXPECT_TRUE(schedule.rebuildAfter({2.6e-4, 1.0}, skin, dt)); // beyond half the skin
    EXPECT_TRUE(schedule.checkDue()); // and the sub-step after a rebuild checks again
}

TEST(DemGuards, AnOverlapBeyondTheLimitStopsWithIdsAndPositions) {
    const auto s = testing::paperSettings(0.5, 0.5);
    particles::ParticleStore store;
    // Two alumina beads placed 20 % of a radius into each other (the limit is 10 %).
    store.addOwned(testing::particleOf(s, 1, 41, Vec3(0, 0, 0.1), Vec3::Zero()));
    store.addOwned(testing::particleOf(s, 1, 42, Vec3(0, 0, 0.1 + 0.006 - 0.0006), Vec3::Zero()));
    dem::DemSystem dem(s, dem::TubeWalls{}, store);
    try {
        dem.initialize();
        FAIL() << "the overlap must stop the run";
    } catch (const ParticleFault& e) {
        const std::string text = e.what();
        EXPECT_NE(text.find("particle 41 (species 1) at (0, 0, 0.1) m"), std::string::npos) << text;
        EXPECT_NE(text.find("particle 42 (species 1) at (0, 0, 0.1054) m"), std::string::npos)
            << text;
        EXPECT_NE(text.find("overlap_guard_fraction"), std::string::npos) << text;
        // The ids travel with the fault, so that the coupling can add the fluid at each.
        EXPECT_EQ(e.particles(), (std::vector<GlobalId>{41, 42}));
    }
}

TEST(DemGuards, ANonFiniteValueStopsWithTheParticle) {
    const auto s = testing::paperSettings(0.5, 0.5);
    particles::ParticleStore store;
    store.addOwned(testing::particleOf(s, 2, 7, Vec3(0, 0, 0.1), Vec3::Zero()));
    dem::DemSystem dem(s, dem::TubeWalls{}, store);
    dem.initialize();
    dem.step();
    store.external_force[0] = Vec3(0, std::nan(""), 0);
    try {
        dem.step();
        FAIL() << "a NaN force must stop the run";
    } catch (const ParticleFault& e) {
        EXPECT_NE(std::string(e.what()).find("particle 7"), std::string::npos) << e.what();
        EXPECT_EQ(e.particles(), std::vector<GlobalId>{7});
    }
}

// Two alumina beads meeting head-on at 1 m/s: with the step at half their Hertz time the
// collision takes two steps, gains or loses energy at random (the stability map measured
// e = 1.23 for e = 0.5), and the impact guard must stop it at the onset even though the case
// accepts the long step; at a fiftieth of it the collision runs through.
TEST(DemGuards, ACollisionTheStepCannotResolveStopsEvenWhenTheStepIsAccepted) {
    const auto run = [](Real fraction_of_hertz_time) {
        dem::DemSettings s = testing::paperSettings(0.5, 0.5);
        const dem::SpeciesSettings& a = s.species[0];
        const Real youngs = a.material.youngs_modulus /
                            (2 * (1 - a.material.poisson_ratio * a.material.poisson_ratio));
        const Real hertz = dem::hertzContactTime(a.mass() / 2, a.radius() / 2, youngs, 1.0);
        s.time_step = fraction_of_hertz_time * hertz;
        s.accept_long_time_step = true;
        particles::ParticleStore store;
        const Real gap = 1e-6; // m, closed within the first step or two
        store.addOwned(testing::particleOf(s, 1, 51, Vec3(0, 0, 0.1), Vec3(0, 0, 0.5)));
        store.addOwned(
            testing::particleOf(s, 1, 52, Vec3(0, 0, 0.1 + 0.006 + gap), Vec3(0, 0, -0.5)));
        dem::DemSystem dem(s, dem::TubeWalls{}, store);
        dem.initialize();
        for (int step = 0; step < 1000; ++step)
            dem.step();
        return store.velocity[0].z() - store.velocity[1].z(); // separation speed afterwards
    };
    try {
        run(0.5);
        FAIL() << "a collision in two steps must stop the run";
    } catch (const Fault& e) {
        const std::string text = e.what();
        EXPECT_NE(text.find("collision the step cannot resolve"), std::string::npos) << text;
        EXPECT_NE(text.find("particle 51"), std::string::npos) << text;
        EXPECT_NE(text.find("particle 52"), std::string::npos) << text;
    }
    // Resolved in fifty steps: the beads part at e = 0.5 of the approach speed, within the 1 %
    // that the default step fraction 0.02 holds (test_restitution).
    const Real parting = run(0.02);
    EXPECT_NEAR(-parting, 0.5, 0.01 * 0.5);
}

} // namespace
} // namespace tubebed
