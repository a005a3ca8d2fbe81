#pragma once
// Error types. InputError is the user's mistake (bad case file, bad command line): the program
// prints its one-line message and exits with status 2. Fault is a run that went wrong
// (instability, solver divergence): it carries a diagnosis and exits with status 3.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace tubebed {

inline constexpr int exit_input_error = 2;
inline constexpr int exit_fault = 3;
// A run stopped on request (SIGTERM/SIGUSR1) after writing its checkpoint, before time.end.
inline constexpr int exit_stopped = 4;

class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class Fault : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A fault that names particles (by id), so that the caller can add what it knows of them.
class ParticleFault : public Fault {
public:
    ParticleFault(const std::string& what, std::vector<std::int64_t> particles)
        : Fault(what), particles_(std::move(particles)) {}
    const std::vector<std::int64_t>& particles() const { return particles_; }

private:
    std::vector<std::int64_t> particles_;
};

// Internal invariant: a failure here is a bug in tubebed, not in the input.
class InternalError : public std::logic_error {
public:
    using std::logic_error::logic_error;
};

[[noreturn]] void throwInternal(const char* condition, const char* file, int line);

} // namespace tubebed

#define TUBEBED_ASSERT(cond)                                                                       \
    do {                                                                                           \
        if (!(cond))                                                                               \
            ::tubebed::throwInternal(#cond, __FILE__, __LINE__);                                   \
    } while (false)
