// Unit tests of the schema building blocks: ranges, number reading, suggestions, formatting.

#include "config/schema.hpp"

#include <gtest/gtest.h>
#include <limits>

namespace tubebed::config::schema {
namespace {

const Document test_document{"test.yaml", "."};

Real realFrom(const std::string& text, const Range& range = unbounded) {
    const YAML::Node node = YAML::Load("value: " + text)["value"];
    return readReal({node, "value", 1, test_document}, range, "m");
}

int integerFrom(const std::string& text, const Range& range = unbounded) {
    const YAML::Node node = YAML::Load("value: " + text)["value"];
    return readInteger({node, "value", 1, test_document}, range, "-");
}

std::string errorOf(const std::function<void()>& action) {
    try {
        action();
    } catch (const InputError& error) {
        return error.what();
    }
    return "(no error)";
}

TEST(Schema, RangeBoundsAndText) {
    EXPECT_FALSE(greaterThan(0).contains(0.0));
    EXPECT_TRUE(greaterThan(0).contains(1e-300));
    EXPECT_TRUE(atLeast(0).contains(0.0));
    EXPECT_TRUE(openAbove(0, 0.5).contains(0.0));
    EXPECT_FALSE(openAbove(0, 0.5).contains(0.5));
    EXPECT_FALSE(openBelow(0, 1).contains(0.0));
    EXPECT_TRUE(openBelow(0, 1).contains(1.0));
    EXPECT_FALSE(closed(1, 4).contains(std::numeric_limits<Real>::quiet_NaN()));
    EXPECT_EQ(greaterThan(0).text(), "> 0");
    EXPECT_EQ(atLeast(0).text(), "≥ 0");
    EXPECT_EQ(openAbove(0, 0.5).text(), "[0, 0.5)");
    EXPECT_EQ(openBelow(0, 1).text(), "(0, 1]");
    EXPECT_EQ(unbounded.text(), "");
}

TEST(Schema, ReadsRealsExactly) {
    // Exact equality: the text is parsed by from_chars, correctly rounded.
    EXPECT_EQ(realFrom("0.0254"), 0.0254);
    EXPECT_EQ(realFrom("300e9"), 300e9);
    EXPECT_EQ(realFrom("+1.5"), 1.5);
    EXPECT_EQ(realFrom("-9.81"), -9.81);
    EXPECT_EQ(realFrom("1000"), 1000.0);
}

TEST(Schema, RejectsBadReals) {
    EXPECT_EQ(errorOf([] { realFrom("1e400"); }),
              "test.yaml:1: value = 1e400 is beyond the range of a double-precision number "
              "(about 1e-308 to 1e308)");
    EXPECT_EQ(errorOf([] { realFrom(".NaN"); }),
              "test.yaml:1: value = .NaN is not a finite number (m)");
    EXPECT_EQ(errorOf([] { realFrom("-.inf"); }),
              "test.yaml:1: value = -.inf is not a finite number (m)");
    EXPECT_EQ(errorOf([] { realFrom("5 mm"); }), "test.yaml:1: value = 5 mm is not a number (m)");
    EXPECT_EQ(errorOf([] { realFrom("0x10"); }), "test.yaml:1: value = 0x10 is not a number (m)");
    EXPECT_EQ(errorOf([] { realFrom("-1", greaterThan(0)); }),
              "test.yaml:1: value = -1 is out of range: must be > 0 (m)");
}

TEST(Schema, ReadsIntegersStrictly) {
    EXPECT_EQ(integerFrom("8"), 8);
    EXPECT_EQ(integerFrom("+3"), 3);
    EXPECT_EQ(errorOf([] { integerFrom("8.0"); }), "test.yaml:1: value = 8.0 is not an integer");
    EXPECT_EQ(errorOf([] { integerFrom("1e3", closed(1, 512)); }),
              "test.yaml:1: value = 1e3 is not an integer (must be in [1, 512])");
    EXPECT_EQ(errorOf([] { integerFrom("99999999999"); }),
              "test.yaml:1: value = 99999999999 is too large for an integer");
    EXPECT_EQ(errorOf([] { integerFrom("0", closed(1, 512)); }),
              "test.yaml:1: value = 0 is out of range: must be in [1, 512]");
}

TEST(Schema, FormatsRealsForExactRoundTrip) {
    for (Real value : {0.0254, 1e-6, 5e-4, 300e9, 0.1 + 0.2, -9.81, 1.0 / 3.0, 1e300}) {
        const std::string text = formatReal(value);
        EXPECT_EQ(realFrom(text), value) << text; // exact: shortest round-trip text
    }
    EXPECT_EQ(formatReal(1e-6), "1.0e-06"); // a point before the exponent for YAML 1.1 readers
    EXPECT_EQ(formatReal(1000.0), "1000");
}

TEST(Schema, QuotesStrings) {
    EXPECT_EQ(formatString("plain"), "\"plain\"");
    EXPECT_EQ(formatString("a \"b\" \\ c"), "\"a \\\"b\\\" \\\\ c\"");
    const std::string tricky = "tab\there: # not a comment";
    EXPECT_EQ(YAML::Load("v: " + formatString(tricky))["v"].Scalar(), tricky);
}

TEST(Schema, EditDistanceAndSuggestions) {
    EXPECT_EQ(editDistance("density", "density"), 0u);
    EXPECT_EQ(editDistance("densty", "density"), 1u);
    EXPECT_EQ(editDistance("", "abc"), 3u);
    EXPECT_EQ(editDistance("partioner", "partitioner"), 2u);
    const std::vector<std::string> known = {"fluid", "fluid.density", "fluid.viscosity", "time",
                                            "time.end"};
    EXPECT_EQ(closestPath("fluid.densty", known), "fluid.density");
    EXPECT_EQ(closestPath("fluid.viscocity", known), "fluid.viscosity");
    EXPECT_EQ(closestPath("fluid.end", known), "time.end");
    EXPECT_EQ(closestPath("colour", known), "");
}

} // namespace
} // namespace tubebed::config::schema
