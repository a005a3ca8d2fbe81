// A diverged pressure solve and a non-finite value stop the run with a Fault on every rank,
// naming what went wrong and where.
#include "core/error.hpp"
#include "fluid_case.hpp"

#include <gtest/gtest.h>
#include <limits>
#include <string>

using namespace tubebed;

namespace {
mesh::OGridSpec smallTube() {
    mesh::OGridSpec spec;
    spec.diameter = 0.0254;
    spec.length = 0.1;
    spec.core_cells = 4;
    spec.radial_cells = 4;
    spec.axial_layers = 10;
    return spec;
}

// The Fault message of the first step, or "" if it did not throw.
std::string faultOfStep(fluidcase::FluidCase& c) {
    try {
        c.solver->step();
    } catch (const Fault& fault) {
        return fault.what();
    }
    return "";
}
} // namespace

TEST(FluidFaults, NonFiniteValueNamesFieldAndCell) {
    fluidcase::FluidCase c(smallTube(), fluid::FluidSettings{});
    // A NaN force in the owned cell holding this point, on whichever rank owns it.
    const GlobalId cell = c.mesh->locate(Vec3(1e-4, 1e-4, 0.05));
    const LocalIndex local = c.plan->localOf(cell);
    const bool mine = local >= 0 && local < c.local->numOwned();
    if (mine)
        c.solver->explicitForce()[static_cast<std::size_t>(local)] =
            Vec3(0, 0, std::numeric_limits<Real>::quiet_NaN());
    const std::string message = faultOfStep(c);
    ASSERT_FALSE(message.empty()) << "no Fault on rank " << c.local->comm().rank();
    // The owner names the field and the cell; the others say where to look.
    if (mine)
        EXPECT_NE(
            message.find("a non-finite momentum source in cell " + std::to_string(cell) + " at ("),
            std::string::npos)
            << message;
    else
        EXPECT_NE(message.find("the first bad cell is on another rank"), std::string::npos)
            << message;
    logInfo() << "fault message: " << message;
}

TEST(FluidFaults, DivergedPressureSolveIsAFault) {
    fluid::FluidSettings settings;
    settings.pressure_absolute_tolerance = 1e-15;
    settings.pressure_relative_tolerance = 1e-14;
    settings.pressure_max_iterations = 1; // cannot reach the tolerance in one iteration
    fluidcase::FluidCase c(smallTube(), settings);
    c.solver->setVelocity(
        fields::VectorField(static_cast<std::size_t>(c.local->numLocal()), Vec3(0, 0, 0.137)));
    const std::string message = faultOfStep(c);
    ASSERT_FALSE(message.empty()) << "no Fault on rank " << c.local->comm().rank();
    EXPECT_NE(message.find("pressure solve"), std::string::npos) << message;
    EXPECT_NE(message.find("cell"), std::string::npos) << message;
    logInfo() << "fault message: " << message;
}
