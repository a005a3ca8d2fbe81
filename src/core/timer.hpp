#pragma once
// Scoped timers per phase ("mesh.build", "dem.contact"), accumulated in a registry and printed
// as a table at the end of a run. Nested scopes simply overlap; names carry the hierarchy.

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace tubebed {

struct TimerEntry {
    std::string name;
    double seconds = 0.0;
    long calls = 0;
};

class TimerRegistry {
public:
    void add(const std::string& name, double seconds);
    std::vector<TimerEntry> entries() const; // sorted by name
    double seconds(const std::string& name) const;
    void clear() { totals_.clear(); }
    // A table with one row per timer: name, total seconds, calls, share of `wall_seconds`.
    std::string summary(double wall_seconds) const;

private:
    std::map<std::string, TimerEntry> totals_;
};

TimerRegistry& timers();

class ScopedTimer {
public:
    explicit ScopedTimer(std::string name, TimerRegistry& registry = timers());
    ScopedTimer(const ScopedTimer&) = delete;
    ScopedTimer& operator=(const ScopedTimer&) = delete;
    ~ScopedTimer();

private:
    std::string name_;
    TimerRegistry& registry_;
    std::chrono::steady_clock::time_point start_;
};

double wallSeconds(); // monotonic seconds since an arbitrary origin
double cpuSeconds();  // CPU time of this process since it started (all its threads), s

// Both clocks at the start of a run (a restarted run starts them again): what monitor.csv's
// wall_time and cpu_time count from.
struct RunStart {
    double wall = wallSeconds();
    double cpu = cpuSeconds();
};

// Progress of a long run: prints "t = 1.20 / 30.00 s (4.0 %), step 2400, wall 0:01:05,
// ETA 0:25:12" at most once every `interval_seconds` of wall time.
class ProgressReporter {
public:
    ProgressReporter(double t_start, double t_end, double interval_seconds = 10.0);
    // Returns the line when one is due (and empty otherwise); the caller logs it.
    std::string update(double t, long step, bool force = false);

private:
    double t_start_, t_end_, interval_;
    double wall_start_, last_print_;
};

std::string formatDuration(double seconds); // h:mm:ss

} // namespace tubebed
