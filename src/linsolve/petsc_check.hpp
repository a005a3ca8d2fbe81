#pragma once
// Internal to src/linsolve: turns a PETSc error code into a Fault naming the call.

#include "core/error.hpp"
#include "parallel/communicator.hpp"

#include <petscsys.h>
#include <string>

namespace tubebed::linsolve {

inline void check(PetscErrorCode error, const char* call) {
    if (error == 0)
        return;
    const char* text = nullptr;
    PetscErrorMessage(error, &text, nullptr);
    throw Fault(std::string("PETSc: ") + call + " failed: " + (text ? text : "unknown error") +
                " (error " + std::to_string(static_cast<int>(error)) + ")");
}

} // namespace tubebed::linsolve
