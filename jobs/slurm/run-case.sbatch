#!/usr/bin/env bash
# One tubebed case on N ranks under Slurm. Usage:
#   sbatch -n 8 jobs/slurm/run-case.sbatch cases/demo.yaml [RUN_DIR]
# The run folder defaults to runs/<case stem>-<job id>. Set TUBEBED_BIN to a tubebed built
# elsewhere (default: build/bin/tubebed of this checkout), and TUBEBED_FROM to a run folder
# holding settled.h5 to start the flow from that settled bed (tubebed run --from).
#SBATCH --job-name=tubebed
#SBATCH --ntasks=2
#SBATCH --time=02:00:00
#SBATCH --output=tubebed-%j.out
# Ask for SIGUSR1 5 minutes before the limit (to the tasks): the run writes a checkpoint and
# stops cleanly; requeued or resubmitted with the same RUN_DIR, it continues from there.
#SBATCH --signal=USR1@300
#SBATCH --requeue
set -euo pipefail

# ---- cluster modules (edit for your site) ----
# module load gcc openmpi petsc hdf5/parallel metis eigen yaml-cpp

root=${SLURM_SUBMIT_DIR:-$(pwd)}
cd "$root"
case_file=${1:?usage: sbatch jobs/slurm/run-case.sbatch CASE.yaml [RUN_DIR]}
stem=$(basename "$case_file" .yaml)
run_dir=${2:-runs/$stem-${SLURM_JOB_ID:-local}}
tubebed=${TUBEBED_BIN:-$root/build/bin/tubebed}
[[ -f jobs/env.sh ]] && source jobs/env.sh

# Inside a job, srun with PMIx (Debian's Open MPI is built with PMIx, not with Slurm's PMI-1/2:
# a plain srun fails in MPI_Init); outside one, mpirun. TUBEBED_LAUNCHER overrides both, e.g.
# TUBEBED_LAUNCHER="srun --mpi=pmi2" or "mpirun" for a site's own MPI.
launcher=(mpirun -n "${SLURM_NTASKS:-2}")
command -v srun >/dev/null 2>&1 && [[ -n "${SLURM_JOB_ID:-}" ]] && launcher=(srun --mpi=pmix)
if [[ -n "${TUBEBED_LAUNCHER:-}" ]]; then
  read -r -a launcher <<<"$TUBEBED_LAUNCHER"
fi

mkdir -p "$run_dir"
# DONE (its wall seconds) marks a finished run, as jobs/paper.sh and jobs/sweep.py do locally:
# a requeued finished job exits at once, and paper.sh --results counts it.
if [[ -f "$run_dir/DONE" ]]; then
  echo "tubebed: $run_dir already finished (DONE)"
  exit 0
fi
start=$SECONDS
echo "tubebed: case $case_file, run folder $run_dir, ${SLURM_NTASKS:-2} ranks"
# Exit status 4: stopped by the USR1 before the limit, with a checkpoint; submit again to go on.
if [[ -f "$run_dir/checkpoint.h5" ]]; then
  echo "tubebed: continuing from $run_dir/checkpoint.h5"
  "${launcher[@]}" "$tubebed" run "$case_file" --restart "$run_dir"
elif [[ -n "${TUBEBED_FROM:-}" ]]; then
  "${launcher[@]}" "$tubebed" run "$case_file" -o "$run_dir" --from "$TUBEBED_FROM"
else
  "${launcher[@]}" "$tubebed" run "$case_file" -o "$run_dir"
fi
echo "$((SECONDS - start))" >"$run_dir/DONE"
