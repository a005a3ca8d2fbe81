#pragma once
// monitor.csv: one row per monitor interval with the run's vital signs, written by rank 0 and
// flushed per row (a killed run keeps every row but the one in flight). Columns, in order
// (SI units; docs/output.md):
//   time            simulated time, s
//   wall_time       wall-clock time since the run started, s
//   ksp_iterations  pressure-solver iterations in the last fluid step
//   mass_imbalance  global continuity residual of the last fluid step, relative to the inflow
//   pressure_drop   cross-section mean pressure at the inlet minus at the outlet, Pa
//   kinetic_energy  translational + rotational kinetic energy of the particles, J
//   max_overlap     largest overlap over the smaller radius of the pair (δ/r), dimensionless
//   z_top, z_int    bed top and layer interface heights, m (bed_heights.hpp)
//   cpu_time        CPU time of all ranks since the run started, summed, s (on a shared
//                   machine it grows with the run's own work, not with the others' load;
//                   MPI's busy waiting counts as CPU time)
// A value that does not exist yet (no fluid solved) is NaN and written as `nan`.

#include "core/types.hpp"
#include "parallel/communicator.hpp"

#include <cstdint>
#include <fstream>
#include <limits>
#include <string>

namespace tubebed::io {

struct MonitorRow {
    static constexpr Real missing = std::numeric_limits<Real>::quiet_NaN();
    Real time = missing;
    Real wall_time = missing;
    std::int64_t ksp_iterations = -1; // negative: no pressure solve (written as nan)
    Real mass_imbalance = missing;
    Real pressure_drop = missing;
    Real kinetic_energy = missing;
    Real max_overlap = missing;
    Real z_top = missing;
    Real z_int = missing;
    Real cpu_time = missing;
};

// The header line, without the line end.
std::string monitorHeader();
// One row as written, without the line end (every real in its shortest exact form).
std::string formatMonitorRow(const MonitorRow& row);

class MonitorWriter {
public:
    enum class Mode { create, append };
    // Collective only in that every rank constructs it; rank 0 opens the file. Mode::create
    // truncates and writes the header; Mode::append (a restarted run) keeps the rows and adds
    // the header only to an empty file. Throws InputError if the file cannot be opened.
    MonitorWriter(const parallel::Communicator& comm, std::string path, Mode mode = Mode::create);

    // Not collective: rank 0 writes the row (its values must already be global), others ignore
    // it. Throws Fault if writing fails.
    void write(const MonitorRow& row);

    const std::string& path() const { return path_; }

private:
    bool root_ = false;
    std::string path_;
    std::ofstream out_;
};

} // namespace tubebed::io
