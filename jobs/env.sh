# shellcheck shell=bash
# Sourced by the job scripts: the environment every tubebed run and test needs.
# Open MPI refuses to run as root unless told twice; containers and CI run as root.
export OMPI_ALLOW_RUN_AS_ROOT=1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# More ranks than cores is fine for tests and small runs (2-core laptops, CI).
export OMPI_MCA_rmaps_base_oversubscribe=1
# Keep PETSc/BLAS from spawning threads on top of the MPI ranks.
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
# The same for a threaded OpenBLAS (install-deps installs the serial one).
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}

# The first python3 on PATH may lack numpy/h5py/matplotlib; Debian's has them.
tubebed_python() {
  local candidate
  for candidate in "${PYTHON:-}" python3 /usr/bin/python3; do
    [[ -n "$candidate" ]] || continue
    if "$candidate" -c 'import numpy, h5py, matplotlib' >/dev/null 2>&1; then
      echo "$candidate"
      return 0
    fi
  done
  echo /usr/bin/python3
}
