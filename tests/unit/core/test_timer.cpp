#include "core/timer.hpp"

#include <gtest/gtest.h>

using namespace tubebed;

TEST(Timer, AccumulatesCallsAndTime) {
    TimerRegistry registry;
    for (int i = 0; i < 3; ++i)
        ScopedTimer timer("phase.a", registry);
    registry.add("phase.b", 2.5);
    const auto entries = registry.entries();
    ASSERT_EQ(entries.size(), 2u);
    EXPECT_EQ(entries[0].name, "phase.a");
    EXPECT_EQ(entries[0].calls, 3);
    EXPECT_GE(entries[0].seconds, 0.0);
    EXPECT_DOUBLE_EQ(registry.seconds("phase.b"), 2.5);
    EXPECT_NE(registry.summary(5.0).find("phase.b"), std::string::npos);
}

TEST(Timer, FormatsDurations) {
    EXPECT_EQ(formatDuration(0), "0:00:00");
    EXPECT_EQ(formatDuration(3725), "1:02:05");
    EXPECT_EQ(formatDuration(-1), "--:--:--");
}

TEST(Progress, ReportsFractionAndEta) {
    ProgressReporter progress(0.0, 10.0, 1e9);
    EXPECT_TRUE(progress.update(1.0, 10).empty()); // not due yet
    const std::string line = progress.update(5.0, 50, true);
    EXPECT_NE(line.find("50.0 %"), std::string::npos) << line;
    EXPECT_NE(line.find("step 50"), std::string::npos) << line;
    EXPECT_NE(line.find("ETA"), std::string::npos) << line;
}
