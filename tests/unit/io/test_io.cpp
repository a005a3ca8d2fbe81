// Output pieces that need no MPI: the bed-height formulas on beds with known answers, the
// monitor.csv text, and the XDMF text.

#include "io/bed_heights.hpp"
#include "io/monitor.hpp"
#include "io/xdmf.hpp"
#include "xml_check.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <vector>

namespace tubebed {
namespace {

// A layered bed: `count` particles of `species` with centres from z0 upwards in steps.
void addColumn(std::vector<Real>& z, std::vector<Real>& radius, std::vector<std::int32_t>& species,
               int count, std::int32_t kind, Real z0, Real step, Real r) {
    for (int i = 0; i < count; ++i) {
        z.push_back(z0 + step * i);
        radius.push_back(r);
        species.push_back(kind);
    }
}

TEST(BedHeights, TopIgnoresOnePercentOfStrays) {
    std::vector<Real> z, radius;
    std::vector<std::int32_t> species;
    addColumn(z, radius, species, 200, 1, 0.003, 0.0005, 0.003); // tops up to 0.1025
    // Order statistics of exact inputs: the answers are the inputs themselves (no rounding).
    EXPECT_EQ(io::bedTop(z, radius), 0.003 + 0.0005 * 197 + 0.003); // 2 strays allowed
    addColumn(z, radius, species, 2, 2, 0.4, 0.01, 0.0024);         // two particles fly off
    // 202 particles: ceil(2.02) = 3 strays allowed, the two flyers and the highest of the
    // column: the fourth highest top is the bed's top.
    EXPECT_EQ(io::bedTop(z, radius), 0.003 + 0.0005 * 198 + 0.003);
    EXPECT_TRUE(std::isnan(io::bedTop({}, {})));
    const std::vector<Real> one_z = {0.01}, one_r = {0.002};
    EXPECT_EQ(io::bedTop(one_z, one_r), 0.012); // a single particle is its own top
}

TEST(BedHeights, InterfaceOfSharpLayersIsTheMidpointOfTheFacingCentres) {
    std::vector<Real> z, radius;
    std::vector<std::int32_t> species;
    addColumn(z, radius, species, 10, 2, 0.0025, 0.001, 0.0024); // species 2 below, to 0.0115
    addColumn(z, radius, species, 10, 1, 0.0155, 0.002, 0.003);  // species 1 above
    EXPECT_DOUBLE_EQ(io::layerInterface(z, species), (0.0115 + 0.0155) / 2); // one division
    // Swapped (inverted) layers: the same formula with species 1 below.
    for (auto& s : species)
        s = 3 - s;
    EXPECT_DOUBLE_EQ(io::layerInterface(z, species), (0.0115 + 0.0155) / 2);
}

TEST(BedHeights, InterfaceCountsAMisplacedParticleOnce) {
    std::vector<Real> z, radius;
    std::vector<std::int32_t> species;
    addColumn(z, radius, species, 20, 2, 0.001, 0.001, 0.0024); // 0.001 .. 0.020
    addColumn(z, radius, species, 20, 1, 0.021, 0.001, 0.003);  // 0.021 .. 0.040
    // One species-1 particle deep in the bottom layer and one species-2 high in the top one:
    // each is one misplaced particle, the split stays between 0.020 and 0.021.
    z.push_back(0.0055);
    radius.push_back(0.003);
    species.push_back(1);
    z.push_back(0.0355);
    radius.push_back(0.0024);
    species.push_back(2);
    EXPECT_DOUBLE_EQ(io::layerInterface(z, species), 0.0205);
    // A third species does not count.
    z.push_back(0.0305);
    radius.push_back(0.001);
    species.push_back(3);
    EXPECT_DOUBLE_EQ(io::layerInterface(z, species), 0.0205);
}

TEST(BedHeights, InterfaceAveragesEqualCostSplits) {
    // Species 2 1 2 1 from the bottom, costs of the splits k = 0..4 counted by hand.
    // With species 2 below: 2,1,2,1,2 → least 1 at k = 1 and 3, heights 1.5 and 3.5.
    // With species 1 below: costs 2,3,2,3,2 → least 2 > 1. So z_int = (1.5 + 3.5) / 2 = 2.5.
    const std::vector<Real> z = {1, 2, 3, 4};
    const std::vector<std::int32_t> species = {2, 1, 2, 1};
    EXPECT_DOUBLE_EQ(io::layerInterface(z, species), 2.5);
    // Undefined without both species.
    const std::vector<std::int32_t> only_one = {1, 1, 1, 1};
    EXPECT_TRUE(std::isnan(io::layerInterface(z, only_one)));
}

TEST(Monitor, RowsReadBackExactly) {
    io::MonitorRow row;
    row.time = 0.1 + 0.2; // not a short decimal: the text must still be exact
    row.wall_time = 12.5;
    row.ksp_iterations = 17;
    row.mass_imbalance = 1.0e-13;
    row.pressure_drop = 1234.5678;
    row.kinetic_energy = 3.0e-7;
    row.max_overlap = 2.0e-6;
    row.z_top = 0.094;
    row.cpu_time = 25.25;
    const std::string text = io::formatMonitorRow(row);
    std::istringstream fields(text);
    std::vector<std::string> cells;
    for (std::string cell; std::getline(fields, cell, ',');)
        cells.push_back(cell);
    ASSERT_EQ(cells.size(), 10u);
    std::istringstream header(io::monitorHeader());
    std::vector<std::string> names;
    for (std::string name; std::getline(header, name, ',');)
        names.push_back(name);
    EXPECT_EQ(names, (std::vector<std::string>{"time", "wall_time", "ksp_iterations",
                                               "mass_imbalance", "pressure_drop", "kinetic_energy",
                                               "max_overlap", "z_top", "z_int", "cpu_time"}));
    EXPECT_EQ(std::strtod(cells[0].c_str(), nullptr), 0.1 + 0.2);
    EXPECT_EQ(cells[2], "17");
    EXPECT_EQ(std::strtod(cells[4].c_str(), nullptr), 1234.5678);
    EXPECT_EQ(cells[8], "nan"); // z_int not set
    EXPECT_EQ(std::strtod(cells[9].c_str(), nullptr), 25.25);
    // A row with no pressure solve says so rather than claiming zero iterations.
    EXPECT_EQ(io::formatMonitorRow(io::MonitorRow{}).substr(0, 12), "nan,nan,nan,");
}

TEST(Xdmf, TextIsWellFormedForAnyNumberOfSteps) {
    const std::vector<io::XdmfParticleStep> steps = {{0, 0.0, 5}, {7, 0.07, 0}};
    const auto elements = testing::parseXml(io::particlesXdmf("particles.h5", steps));
    int grids = 0;
    for (const auto& element : elements)
        grids += element.name == "Grid" ? 1 : 0;
    EXPECT_EQ(grids, 3); // the collection and two steps
    EXPECT_NO_THROW(testing::parseXml(io::particlesXdmf("particles.h5", {})));
    const std::vector<io::XdmfFieldStep> field_steps = {{3, 0.5}};
    const auto field_elements = testing::parseXml(io::fieldsXdmf("fields.h5", 60, 24, field_steps));
    int cell_attributes = 0;
    for (const auto& element : field_elements)
        if (element.name == "Attribute" && element.attributes.at("Center") == "Cell")
            ++cell_attributes;
    EXPECT_EQ(cell_attributes, 3); // eps, U, p
    // The checker itself must reject broken XML, or the tests above prove nothing.
    EXPECT_THROW(testing::parseXml("<a><b></a></b>"), std::runtime_error);
    EXPECT_THROW(testing::parseXml("<a x=1></a>"), std::runtime_error);
    EXPECT_THROW(testing::parseXml("<a></a><b/>"), std::runtime_error);
}

std::string fileText(const std::filesystem::path& path) {
    std::ifstream in(path);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

TEST(Xdmf, SidecarIsRewrittenWhileSmallAndOnRequestOnceLarge) {
    const auto folder =
        std::filesystem::path(TUBEBED_BINARY_DIR) / "test-output" / "io" / "sidecar";
    std::filesystem::create_directories(folder);
    const auto path = folder / "s.xdmf";
    const std::string small = "      <Grid Name=\"small\"/>\n";
    const std::string large = "      <Grid Name=\"large\">" +
                              std::string(io::XdmfSidecar::always_rewrite_below, ' ') + "</Grid>\n";
    {
        io::XdmfSidecar sidecar(path.string(), "test");
        EXPECT_NO_THROW(testing::parseXml(fileText(path))); // valid before any grid
        sidecar.add(small);
        EXPECT_NE(fileText(path).find("small"), std::string::npos); // small: at once
        sidecar.add(large); // large and well within max_lag_seconds of the last rewrite
        EXPECT_FALSE(sidecar.current());
        EXPECT_EQ(fileText(path).find("large"), std::string::npos);
        EXPECT_NO_THROW(testing::parseXml(fileText(path))); // the old text is still whole
        sidecar.update();
        EXPECT_TRUE(sidecar.current());
        EXPECT_NE(fileText(path).find("large"), std::string::npos);
        sidecar.add("      <Grid Name=\"last\"/>\n");
    }
    // The destructor brings the file up to date.
    const std::string final_text = fileText(path);
    EXPECT_NE(final_text.find("last"), std::string::npos);
    EXPECT_NO_THROW(testing::parseXml(final_text));
}

} // namespace
} // namespace tubebed
