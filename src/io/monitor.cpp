// monitor.csv writer (see monitor.hpp).

#include "io/monitor.hpp"

#include "core/error.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>

namespace tubebed::io {
namespace {

std::string shortestExact(Real value) {
    if (std::isnan(value))
        return "nan";
    std::array<char, 32> text{};
    const auto result = std::to_chars(text.data(), text.data() + text.size(), value);
    return std::string(text.data(), result.ptr);
}

} // namespace

std::string monitorHeader() {
    return "time,wall_time,ksp_iterations,mass_imbalance,pressure_drop,kinetic_energy,"
           "max_overlap,z_top,z_int,cpu_time";
}

std::string formatMonitorRow(const MonitorRow& row) {
    return shortestExact(row.time) + ',' + shortestExact(row.wall_time) + ',' +
           (row.ksp_iterations < 0 ? std::string("nan") : std::to_string(row.ksp_iterations)) +
           ',' + shortestExact(row.mass_imbalance) + ',' + shortestExact(row.pressure_drop) + ',' +
           shortestExact(row.kinetic_energy) + ',' + shortestExact(row.max_overlap) + ',' +
           shortestExact(row.z_top) + ',' + shortestExact(row.z_int) + ',' +
           shortestExact(row.cpu_time);
}

MonitorWriter::MonitorWriter(const parallel::Communicator& comm, std::string path, Mode mode)
    : root_(comm.isRoot()), path_(std::move(path)) {
    if (!root_)
        return;
    std::error_code error;
    const bool has_rows = mode == Mode::append && std::filesystem::exists(path_, error) &&
                          std::filesystem::file_size(path_, error) > 0;
    out_.open(path_, mode == Mode::append ? std::ios::app : std::ios::trunc);
    if (!out_)
        throw InputError("cannot open monitor file '" + path_ + "' for writing");
    if (!has_rows)
        out_ << monitorHeader() << '\n' << std::flush;
}

void MonitorWriter::write(const MonitorRow& row) {
    if (!root_)
        return;
    out_ << formatMonitorRow(row) << '\n' << std::flush;
    if (!out_)
        throw Fault("cannot write monitor file '" + path_ + "'");
}

} // namespace tubebed::io
