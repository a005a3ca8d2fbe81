#include "core/timer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace tubebed {

TimerRegistry& timers() {
    static TimerRegistry instance;
    return instance;
}

void TimerRegistry::add(const std::string& name, double seconds) {
    auto& entry = totals_[name];
    entry.name = name;
    entry.seconds += seconds;
    ++entry.calls;
}

std::vector<TimerEntry> TimerRegistry::entries() const {
    std::vector<TimerEntry> out;
    out.reserve(totals_.size());
    for (const auto& [name, entry] : totals_)
        out.push_back(entry);
    return out;
}

double TimerRegistry::seconds(const std::string& name) const {
    auto it = totals_.find(name);
    return it == totals_.end() ? 0.0 : it->second.seconds;
}

std::string TimerRegistry::summary(double wall_seconds) const {
    std::string out = "phase                              seconds      calls   share\n";
    char row[160];
    for (const auto& [name, entry] : totals_) {
        const double share = wall_seconds > 0 ? 100.0 * entry.seconds / wall_seconds : 0.0;
        std::snprintf(row, sizeof row, "%-32s %10.3f %10ld %6.1f %%\n", name.c_str(), entry.seconds,
                      entry.calls, share);
        out += row;
    }
    return out;
}

double cpuSeconds() {
    timespec now{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
    return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

double wallSeconds() {
    using clock = std::chrono::steady_clock;
    return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

ScopedTimer::ScopedTimer(std::string name, TimerRegistry& registry)
    : name_(std::move(name)), registry_(registry), start_(std::chrono::steady_clock::now()) {}

ScopedTimer::~ScopedTimer() {
    const auto elapsed = std::chrono::steady_clock::now() - start_;
    registry_.add(name_, std::chrono::duration<double>(elapsed).count());
}

std::string formatDuration(double seconds) {
    if (!std::isfinite(seconds) || seconds < 0)
        return "--:--:--";
    const long total = std::lround(seconds);
    char text[32];
    std::snprintf(text, sizeof text, "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60,
                  total % 60);
    return text;
}

ProgressReporter::ProgressReporter(double t_start, double t_end, double interval_seconds)
    : t_start_(t_start), t_end_(t_end), interval_(interval_seconds), wall_start_(wallSeconds()),
      last_print_(wall_start_) {}

std::string ProgressReporter::update(double t, long step, bool force) {
    const double now = wallSeconds();
    if (!force && now - last_print_ < interval_)
        return {};
    last_print_ = now;
    const double elapsed = now - wall_start_;
    const double done = std::clamp((t - t_start_) / std::max(t_end_ - t_start_, 1e-300), 0.0, 1.0);
    const double eta = done > 0 ? elapsed * (1.0 - done) / done : -1.0;
    char line[200];
    std::snprintf(line, sizeof line, "t = %.4f / %.4f s (%.1f %%), step %ld, wall %s, ETA %s", t,
                  t_end_, 100.0 * done, step, formatDuration(elapsed).c_str(),
                  formatDuration(eta).c_str());
    return line;
}

} // namespace tubebed
