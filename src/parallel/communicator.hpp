#pragma once
// MPI start-up and the communicator wrapper. This is the one header of the project that
// includes mpi.h; io and linsolve include it to hand raw() to HDF5 and PETSc, everyone else
// talks to the other ranks through the functions below.

#include "core/types.hpp"

#include <cstdint>
#include <mpi.h>
#include <span>
#include <string>
#include <vector>

namespace tubebed::parallel {

// Initialises MPI (funneled threading: only the main thread calls MPI) and finalises it when
// destroyed. At most one per program run: MPI cannot be initialised twice.
class MpiSession {
public:
    MpiSession(int& argc, char**& argv);
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;

    static bool active();
};

// A non-owning handle on an MPI communicator (MPI_COMM_WORLD by default).
class Communicator {
public:
    Communicator() : Communicator(MPI_COMM_WORLD) {}
    explicit Communicator(MPI_Comm comm);

    int rank() const { return rank_; }
    int size() const { return size_; }
    bool isRoot() const { return rank_ == 0; }
    MPI_Comm raw() const { return comm_; }

    void barrier() const;

    double sum(double value) const;
    double min(double value) const;
    double max(double value) const;
    std::int64_t sum(std::int64_t value) const;
    std::int64_t min(std::int64_t value) const;
    std::int64_t max(std::int64_t value) const;
    int sum(int value) const;
    int min(int value) const;
    int max(int value) const;
    Vec3 sum(const Vec3& value) const; // componentwise
    Vec3 min(const Vec3& value) const;
    Vec3 max(const Vec3& value) const;
    // In place, elementwise over ranks.
    void sumInPlace(std::span<double> values) const;
    void sumInPlace(std::span<std::int64_t> values) const;

    // Sum of the values of the lower ranks (0 on rank 0): the offset of this rank's rows in a
    // globally numbered array.
    std::int64_t exclusiveScan(std::int64_t value) const;

    // One value per rank, indexed by rank.
    std::vector<int> allgather(int value) const;
    std::vector<std::int64_t> allgather(std::int64_t value) const;
    std::vector<double> allgather(double value) const;
    // Every rank's span concatenated in rank order.
    std::vector<int> allgatherv(std::span<const int> values) const;
    std::vector<std::int64_t> allgatherv(std::span<const std::int64_t> values) const;
    std::vector<double> allgatherv(std::span<const double> values) const;
    // The same into a buffer of the caller's, with the counts and displacements known (no
    // allocation, no exchange of the counts): for gathers repeated many times per step.
    void allgatherv(std::span<const double> values, std::span<double> all,
                    std::span<const int> counts, std::span<const int> displacements) const;
    // The same where each rank's part already sits in `all` at its displacement.
    void allgathervInPlace(std::span<double> all, std::span<const int> counts,
                           std::span<const int> displacements) const;

    // The root's string on every rank.
    std::string broadcast(const std::string& text, int root = 0) const;

    // Ends every rank of the run at once (a fault on one rank that the others cannot see).
    [[noreturn]] void abort(int exit_code) const;

private:
    MPI_Comm comm_;
    int rank_ = 0;
    int size_ = 1;
};

// Throws Fault naming the call when an MPI function did not return MPI_SUCCESS.
void checkMpi(int result, const char* call);

} // namespace tubebed::parallel
