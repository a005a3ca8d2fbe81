#pragma once
// Rank-aware logger: info and warnings print on rank 0 only; errors print on any rank, prefixed
// with the rank, so that a fault on rank 3 of 64 is not lost. The rank is told once at start-up
// by the driver (core knows nothing of MPI). An optional file (the run's log.txt) receives a
// copy of everything rank 0 prints.

#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <string_view>

namespace tubebed {

enum class LogLevel { debug, info, warning, error };

class Logger {
public:
    void setRank(int rank, int size);
    void setLevel(LogLevel level) { level_ = level; }
    LogLevel level() const { return level_; }
    void openFile(const std::string& path); // rank 0 only; appends
    void closeFile();

    void debug(std::string_view message) { write(LogLevel::debug, message); }
    void info(std::string_view message) { write(LogLevel::info, message); }
    void warning(std::string_view message) { write(LogLevel::warning, message); }
    void error(std::string_view message) { write(LogLevel::error, message); }

    int rank() const { return rank_; }
    int size() const { return size_; }
    bool isRoot() const { return rank_ == 0; }

private:
    friend class LogLine;
    void write(LogLevel level, std::string_view message);

    int rank_ = 0;
    int size_ = 1;
    LogLevel level_ = LogLevel::info;
    std::ofstream file_;
    std::mutex mutex_;
};

Logger& log();

// Builds a message with operator<< and hands it to the logger: logInfo() << "cells " << n;
class LogLine {
public:
    LogLine(LogLevel level) : level_(level) {}
    LogLine(const LogLine&) = delete;
    LogLine& operator=(const LogLine&) = delete;
    ~LogLine();
    template <typename T>
    LogLine& operator<<(const T& value) {
        stream_ << value;
        return *this;
    }

private:
    LogLevel level_;
    std::ostringstream stream_;
};

inline LogLine logInfo() {
    return LogLine(LogLevel::info);
}
inline LogLine logWarning() {
    return LogLine(LogLevel::warning);
}
inline LogLine logError() {
    return LogLine(LogLevel::error);
}
inline LogLine logDebug() {
    return LogLine(LogLevel::debug);
}

} // namespace tubebed
