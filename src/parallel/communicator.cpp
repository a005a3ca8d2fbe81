// MPI session and communicator wrapper.
#include "parallel/communicator.hpp"

#include "core/error.hpp"

#include <cstdlib>
#include <limits>
#include <string>

namespace tubebed::parallel {

namespace {

bool session_started = false;

template <typename T>
MPI_Datatype mpiType();
template <>
MPI_Datatype mpiType<int>() {
    return MPI_INT;
}
template <>
MPI_Datatype mpiType<std::int64_t>() {
    return MPI_INT64_T;
}
template <>
MPI_Datatype mpiType<double>() {
    return MPI_DOUBLE;
}

template <typename T>
T allreduce(MPI_Comm comm, T value, MPI_Op op) {
    T result{};
    checkMpi(MPI_Allreduce(&value, &result, 1, mpiType<T>(), op, comm), "MPI_Allreduce");
    return result;
}

Vec3 allreduceVec3(MPI_Comm comm, const Vec3& value, MPI_Op op) {
    Vec3 result;
    checkMpi(MPI_Allreduce(value.data(), result.data(), 3, MPI_DOUBLE, op, comm), "MPI_Allreduce");
    return result;
}

template <typename T>
std::vector<T> allgatherOne(MPI_Comm comm, int size, T value) {
    std::vector<T> result(static_cast<std::size_t>(size));
    checkMpi(MPI_Allgather(&value, 1, mpiType<T>(), result.data(), 1, mpiType<T>(), comm),
             "MPI_Allgather");
    return result;
}

template <typename T>
std::vector<T> allgatherMany(MPI_Comm comm, int size, std::span<const T> values) {
    const auto counts = allgatherOne<int>(comm, size, static_cast<int>(values.size()));
    std::vector<int> displacements(counts.size(), 0);
    std::int64_t total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
        if (total > std::numeric_limits<int>::max())
            throw Fault("allgatherv: more than 2^31 values in total");
        displacements[r] = static_cast<int>(total);
        total += counts[r];
    }
    std::vector<T> result(static_cast<std::size_t>(total));
    checkMpi(MPI_Allgatherv(values.data(), static_cast<int>(values.size()), mpiType<T>(),
                            result.data(), counts.data(), displacements.data(), mpiType<T>(), comm),
             "MPI_Allgatherv");
    return result;
}

} // namespace

void checkMpi(int result, const char* call) {
    if (result == MPI_SUCCESS)
        return;
    char message[MPI_MAX_ERROR_STRING];
    int length = 0;
    MPI_Error_string(result, message, &length);
    throw Fault(std::string(call) +
                " failed: " + std::string(message, static_cast<std::size_t>(length)));
}

MpiSession::MpiSession(int& argc, char**& argv) {
    int already = 0;
    MPI_Initialized(&already);
    if (session_started || already)
        throw InternalError("MPI initialised twice (only one MpiSession per program)");
    int provided = 0;
    checkMpi(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    session_started = true;
}

MpiSession::~MpiSession() {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized)
        MPI_Finalize();
}

bool MpiSession::active() {
    int initialized = 0;
    int finalized = 0;
    MPI_Initialized(&initialized);
    MPI_Finalized(&finalized);
    return initialized && !finalized;
}

Communicator::Communicator(MPI_Comm comm) : comm_(comm) {
    checkMpi(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    checkMpi(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
}

void Communicator::barrier() const {
    checkMpi(MPI_Barrier(comm_), "MPI_Barrier");
}

double Communicator::sum(double value) const {
    return allreduce(comm_, value, MPI_SUM);
}
double Communicator::min(double value) const {
    return allreduce(comm_, value, MPI_MIN);
}
double Communicator::max(double value) const {
    return allreduce(comm_, value, MPI_MAX);
}
std::int64_t Communicator::sum(std::int64_t value) const {
    return allreduce(comm_, value, MPI_SUM);
}
std::int64_t Communicator::min(std::int64_t value) const {
    return allreduce(comm_, value, MPI_MIN);
}
std::int64_t Communicator::max(std::int64_t value) const {
    return allreduce(comm_, value, MPI_MAX);
}
int Communicator::sum(int value) const {
    return allreduce(comm_, value, MPI_SUM);
}
int Communicator::min(int value) const {
    return allreduce(comm_, value, MPI_MIN);
}
int Communicator::max(int value) const {
    return allreduce(comm_, value, MPI_MAX);
}
Vec3 Communicator::sum(const Vec3& value) const {
    return allreduceVec3(comm_, value, MPI_SUM);
}
Vec3 Communicator::min(const Vec3& value) const {
    return allreduceVec3(comm_, value, MPI_MIN);
}
Vec3 Communicator::max(const Vec3& value) const {
    return allreduceVec3(comm_, value, MPI_MAX);
}

void Communicator::sumInPlace(std::span<double> values) const {
    checkMpi(MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_DOUBLE,
                           MPI_SUM, comm_),
             "MPI_Allreduce");
}

void Communicator::sumInPlace(std::span<std::int64_t> values) const {
    checkMpi(MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()),
                           MPI_INT64_T, MPI_SUM, comm_),
             "MPI_Allreduce");
}

std::int64_t Communicator::exclusiveScan(std::int64_t value) const {
    std::int64_t result = 0;
    checkMpi(MPI_Exscan(&value, &result, 1, MPI_INT64_T, MPI_SUM, comm_), "MPI_Exscan");
    // MPI leaves rank 0's result undefined.
    return rank_ == 0 ? 0 : result;
}

std::vector<int> Communicator::allgather(int value) const {
    return allgatherOne(comm_, size_, value);
}
std::vector<std::int64_t> Communicator::allgather(std::int64_t value) const {
    return allgatherOne(comm_, size_, value);
}
std::vector<double> Communicator::allgather(double value) const {
    return allgatherOne(comm_, size_, value);
}
std::vector<int> Communicator::allgatherv(std::span<const int> values) const {
    return allgatherMany(comm_, size_, values);
}
std::vector<std::int64_t> Communicator::allgatherv(std::span<const std::int64_t> values) const {
    return allgatherMany(comm_, size_, values);
}
std::vector<double> Communicator::allgatherv(std::span<const double> values) const {
    return allgatherMany(comm_, size_, values);
}
void Communicator::allgatherv(std::span<const double> values, std::span<double> all,
                              std::span<const int> counts,
                              std::span<const int> displacements) const {
    checkMpi(MPI_Allgatherv(values.data(), static_cast<int>(values.size()), MPI_DOUBLE, all.data(),
                            counts.data(), displacements.data(), MPI_DOUBLE, comm_),
             "MPI_Allgatherv");
}

void Communicator::allgathervInPlace(std::span<double> all, std::span<const int> counts,
                                     std::span<const int> displacements) const {
    checkMpi(MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, all.data(), counts.data(),
                            displacements.data(), MPI_DOUBLE, comm_),
             "MPI_Allgatherv");
}

std::string Communicator::broadcast(const std::string& text, int root) const {
    auto length = static_cast<std::int64_t>(text.size());
    checkMpi(MPI_Bcast(&length, 1, MPI_INT64_T, root, comm_), "MPI_Bcast");
    if (length > std::numeric_limits<int>::max())
        throw Fault("broadcast: string longer than 2^31 bytes");
    std::string result = rank_ == root ? text : std::string(static_cast<std::size_t>(length), '\0');
    checkMpi(MPI_Bcast(result.data(), static_cast<int>(length), MPI_CHAR, root, comm_),
             "MPI_Bcast");
    return result;
}

void Communicator::abort(int exit_code) const {
    MPI_Abort(comm_, exit_code);
    std::abort(); // MPI_Abort does not return; this tells the compiler so.
}

} // namespace tubebed::parallel
