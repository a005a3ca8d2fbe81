#include "core/log.hpp"

#include <iostream>

namespace tubebed {

Logger& log() {
    static Logger instance;
    return instance;
}

void Logger::setRank(int rank, int size) {
    rank_ = rank;
    size_ = size;
}

void Logger::openFile(const std::string& path) {
    if (rank_ != 0)
        return;
    file_.open(path, std::ios::app);
}

void Logger::closeFile() {
    if (file_.is_open())
        file_.close();
}

void Logger::write(LogLevel level, std::string_view message) {
    if (level < level_)
        return;
    if (level != LogLevel::error && rank_ != 0)
        return;
    std::lock_guard lock(mutex_);
    std::string line;
    if (level == LogLevel::error)
        line = size_ > 1 ? "error [rank " + std::to_string(rank_) + "]: " : "error: ";
    else if (level == LogLevel::warning)
        line = "warning: ";
    line += message;
    auto& out = level >= LogLevel::warning ? std::cerr : std::cout;
    out << line << '\n';
    out.flush();
    if (file_.is_open()) {
        file_ << line << '\n';
        file_.flush();
    }
}

LogLine::~LogLine() {
    log().write(level_, stream_.str());
}

} // namespace tubebed
