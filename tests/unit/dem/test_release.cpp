// A species held until its release time (species[].release_time, the sequential pour of the
// paper's beds): a held particle does not move under gravity, and once released it falls from
// rest as a free particle does from t = 0. Velocity Verlet integrates a constant force exactly,
// so both falls are compared with ½ g t² to round-off, measured from the step at which the
// release takes effect (the first step starting at or after the release time).

#include "dem/dem_system.hpp"
#include "dem_test_setup.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace tubebed {
namespace {

constexpr Real g = 9.81;
constexpr Real z_start = 0.3;

struct Fall {
    particles::ParticleStore store;
    dem::DemSettings settings;
    std::unique_ptr<dem::DemSystem> dem;

    explicit Fall(Real release_time) {
        settings = testing::paperSettings(0.5, 0.5);
        settings.gravity = Vec3(0, 0, -g);
        settings.species[0].release_time = release_time; // alumina held, aluminum free
        // Far apart, on the axis: neither touches the other or a wall during the test.
        store.addOwned(testing::particleOf(settings, 1, 0, Vec3(0, 0, z_start), Vec3::Zero()));
        store.addOwned(
            testing::particleOf(settings, 2, 1, Vec3(0, 0, z_start - 0.1), Vec3::Zero()));
        dem = std::make_unique<dem::DemSystem>(settings, dem::TubeWalls{0.0127, 0.0, 0.45}, store);
        dem->initialize();
    }
    const Vec3& position(GlobalId id) const {
        for (std::size_t i = 0; i < store.numOwned(); ++i)
            if (store.id[i] == id)
                return store.position[i];
        throw std::logic_error("particle lost");
    }
    const Vec3& velocity(GlobalId id) const {
        for (std::size_t i = 0; i < store.numOwned(); ++i)
            if (store.id[i] == id)
                return store.velocity[i];
        throw std::logic_error("particle lost");
    }
};

// Round-off of a few hundred steps on positions of order 0.3 m and speeds of order 0.1 m/s.
constexpr Real position_tolerance = 1e-12; // m
constexpr Real velocity_tolerance = 1e-12; // m/s

TEST(DemRelease, AHeldSpeciesStaysStillThenFallsFromRest) {
    const Real release = 0.005;
    Fall fall(release);
    const Real dt = fall.dem->timeStep();
    Real released_at = -1;
    while (fall.dem->time() < 0.02) {
        const Real start = fall.dem->time();
        fall.dem->step();
        const Real t = fall.dem->time();
        // The free particle falls from t = 0 throughout.
        EXPECT_NEAR(fall.position(1).z(), z_start - 0.1 - 0.5 * g * t * t, position_tolerance);
        if (start < release) {
            EXPECT_EQ(fall.position(0), Vec3(0, 0, z_start)) << "t = " << t;
            EXPECT_EQ(fall.velocity(0), Vec3::Zero()) << "t = " << t;
            continue;
        }
        if (released_at < 0)
            released_at = start;
        const Real since = t - released_at;
        EXPECT_NEAR(fall.position(0).z(), z_start - 0.5 * g * since * since, position_tolerance)
            << "t = " << t;
        EXPECT_NEAR(fall.velocity(0).z(), -g * since, velocity_tolerance) << "t = " << t;
    }
    // The release took effect within one step of the time asked for.
    EXPECT_GE(released_at, release);
    EXPECT_LT(released_at, release + dt * (1 + 1e-9));
    EXPECT_LT(fall.position(0).z(), z_start - 0.5 * g * 0.01 * 0.01); // it did fall
}

// A restart past the release time (DemSystem::setClock) continues with the species free.
TEST(DemRelease, ARestartPastTheReleaseTimeStartsFree) {
    Fall fall(0.005);
    fall.dem->setClock(0.01, 1000);
    fall.dem->step();
    EXPECT_LT(fall.velocity(0).z(), 0);
    // Before the release, a restart keeps it held.
    Fall early(0.005);
    early.dem->setClock(0.001, 100);
    early.dem->step();
    EXPECT_EQ(early.velocity(0), Vec3::Zero());
}

} // namespace
} // namespace tubebed
