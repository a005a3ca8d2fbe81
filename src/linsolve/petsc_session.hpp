#pragma once
// PETSc start-up on the MPI that the program already runs. initialize() is idempotent; PETSc
// is finalised automatically just before MPI is (through an attribute on MPI_COMM_SELF, whose
// delete callback MPI_Finalize runs first), so no object of the caller's has to outlive it.
// Options: the command line given to initialize() and any text added by insertOptions() (the
// case file's solver options) go into PETSc's global options database; each solver reads the
// ones with its own prefix (e.g. -pressure_ksp_type).

#include <string>

namespace tubebed::linsolve {

// argc/argv may be null; options on the command line then come only from insertOptions().
void initialize(int* argc = nullptr, char*** argv = nullptr);
bool initialized();

// Adds options ("-pressure_pc_type hypre -pressure_ksp_rtol 1e-8"). Initialises if needed.
void insertOptions(const std::string& options);
// Whether an option (with its leading '-') is set in the database.
bool hasOption(const std::string& name);

// Whether this PETSc was built with hypre (BoomerAMG available as -pc_type hypre).
bool haveHypre();

} // namespace tubebed::linsolve
