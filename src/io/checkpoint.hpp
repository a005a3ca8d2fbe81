#pragma once
// checkpoint.h5: the state a run needs to continue, as named flat arrays of doubles and
// integers in global order (cells by global id, particles in any order with their ids), so that
// a run restarts on any number of ranks. Written by rank 0 alone, serially, from arrays every
// rank already holds: to `checkpoint.h5.tmp`, flushed and closed, then renamed over the old
// checkpoint, so that a run killed at any moment leaves the previous checkpoint or the new one,
// never half of one. Read by every rank, whole (the state of a tube bed is a few MB).
// Layout: docs/output.md.

#include "parallel/communicator.hpp"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace tubebed::io {

struct CheckpointData {
    std::map<std::string, std::vector<double>> reals;
    std::map<std::string, std::vector<std::int64_t>> integers;
    std::map<std::string, double> attributes; // time, step, ...
    std::string case_yaml;

    // Throws InputError naming the file and the array when it is missing.
    const std::vector<double>& real(const std::string& name, const std::string& path) const;
    const std::vector<std::int64_t>& integer(const std::string& name,
                                             const std::string& path) const;
    double attribute(const std::string& name, const std::string& path) const;
};

// Collective (the others wait for rank 0's rename). Throws Fault on a write error.
void writeCheckpoint(const parallel::Communicator& comm, const std::string& path,
                     const CheckpointData& data);
// Not collective. Throws InputError if the file is missing or not a checkpoint.
CheckpointData readCheckpoint(const std::string& path);

} // namespace tubebed::io
