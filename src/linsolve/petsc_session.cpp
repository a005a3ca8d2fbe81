// PETSc initialisation and finalisation hooked to MPI's.
#include "linsolve/petsc_session.hpp"

#include "core/error.hpp"
#include "linsolve/petsc_check.hpp"

#include <petscsys.h>

namespace tubebed::linsolve {

namespace {

int finalizeAtMpiFinalize(MPI_Comm, int, void*, void*) {
    PetscBool petsc_up = PETSC_FALSE;
    PetscInitialized(&petsc_up);
    PetscBool petsc_down = PETSC_FALSE;
    PetscFinalized(&petsc_down);
    if (petsc_up && !petsc_down)
        PetscFinalize();
    return MPI_SUCCESS;
}

} // namespace

bool initialized() {
    PetscBool up = PETSC_FALSE;
    PetscInitialized(&up);
    return up == PETSC_TRUE;
}

void initialize(int* argc, char*** argv) {
    if (initialized())
        return;
    int mpi_up = 0;
    MPI_Initialized(&mpi_up);
    if (!mpi_up)
        throw InternalError("PETSc must be initialised after MPI (MpiSession)");
    const PetscErrorCode error = (argc && argv) ? PetscInitialize(argc, argv, nullptr, nullptr)
                                                : PetscInitializeNoArguments();
    if (error)
        throw Fault("PETSc initialisation failed (error " + std::to_string(error) + ")");
    // Errors come back as codes and become exceptions here, without PETSc's own traceback.
    check(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr), "PetscPushErrorHandler");
    int keyval = MPI_KEYVAL_INVALID;
    parallel::checkMpi(
        MPI_Comm_create_keyval(MPI_COMM_NULL_COPY_FN, finalizeAtMpiFinalize, &keyval, nullptr),
        "MPI_Comm_create_keyval");
    parallel::checkMpi(MPI_Comm_set_attr(MPI_COMM_SELF, keyval, nullptr), "MPI_Comm_set_attr");
}

void insertOptions(const std::string& options) {
    initialize();
    if (!options.empty())
        check(PetscOptionsInsertString(nullptr, options.c_str()), "PetscOptionsInsertString");
}

bool hasOption(const std::string& name) {
    initialize();
    PetscBool set = PETSC_FALSE;
    check(PetscOptionsHasName(nullptr, nullptr, name.c_str(), &set), "PetscOptionsHasName");
    return set == PETSC_TRUE;
}

bool haveHypre() {
#if defined(PETSC_HAVE_HYPRE)
    return true;
#else
    return false;
#endif
}

} // namespace tubebed::linsolve
