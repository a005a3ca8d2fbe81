#!/bin/bash
# The OpenFOAM peer of the fluid benchmark: pisoFoam (laminar) on exactly tubebed's tube mesh
# (exported by tubebed-bench-fluid --write-foam), with the benchmark's settings: water
# (ν = 1e-6 m²/s), uniform inlet 0.137 m/s, plug-flow start, Δt = 5e-4 s, Euler, Gauss linear
# convection, corrected Laplacian, PISO with 2 correctors and no non-orthogonal correctors,
# p by GAMG + DICGaussSeidel (tolerance 1e-6, relTol 0.01, pFinal relTol 0), U by
# symGaussSeidel (tolerance 1e-5).
#
# Usage: pisofoam_tube.sh WORKDIR RANKS STEPS [TIMED_FROM] [PROBES=0|1]
#   BENCH_FLUID: path of tubebed-bench-fluid (default: build/bin/tubebed-bench-fluid)
#   MESH_ARGS:   mesh options for it (default "--core 8 --radial 8 --layers 100": tube-32k)
# Prints "PEER ms_per_step=X p_iterations=Y" (median wall time of the steps after TIMED_FROM,
# from wall-clock stamps on every log line: OpenFOAM's own clock has 1 s resolution) and, with
# PROBES=1, writes WORKDIR/probes.txt: t, area-mean inlet p (Pa, ρ = 1000) and u_z on the
# axis at z = 0.1, 0.2, 0.4 m.
set -euo pipefail
WORK=$1; RANKS=$2; STEPS=$3; FROM=${4:-50}; PROBES=${5:-0}
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../../.." && pwd)
BENCH=${BENCH_FLUID:-$ROOT/build/bin/tubebed-bench-fluid}
MESH_ARGS=${MESH_ARGS:-"--core 8 --radial 8 --layers 100"}
if ! command -v pisoFoam >/dev/null 2>&1; then
    echo "PEER unavailable: OpenFOAM (pisoFoam) is not installed here; install it with" \
         "'apt-get install openfoam' (Debian 12: OpenFOAM v1912) to run the comparison."
    exit 3
fi
# Debian's etc/bashrc is broken; the solvers only need the project directory.
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
CASE=$WORK/case
rm -rf "$CASE"
mkdir -p "$CASE/0" "$CASE/constant" "$CASE/system"
# MESH_ARGS is a list of options: split on purpose.
# shellcheck disable=SC2086
mpiexec --allow-run-as-root -n 1 "$BENCH" $MESH_ARGS --write-foam "$CASE" >/dev/null

header() { printf 'FoamFile\n{\n    version 2.0;\n    format ascii;\n    class %s;\n    object %s;\n}\n' "$1" "$2"; }
END_TIME=$(awk -v n="$STEPS" 'BEGIN { printf "%.6g", n * 5e-4 }')
{ header volVectorField U
  cat <<'DICT'
dimensions [0 1 -1 0 0 0 0];
internalField uniform (0 0 0.137);
boundaryField
{
    inlet  { type fixedValue; value uniform (0 0 0.137); }
    outlet { type zeroGradient; }
    wall   { type noSlip; }
}
DICT
} > "$CASE/0/U"
{ header volScalarField p
  cat <<'DICT'
dimensions [0 2 -2 0 0 0 0];
internalField uniform 0;
boundaryField
{
    inlet  { type zeroGradient; }
    outlet { type fixedValue; value uniform 0; }
    wall   { type zeroGradient; }
}
DICT
} > "$CASE/0/p"
{ header dictionary transportProperties; echo "transportModel Newtonian;"; echo "nu 1e-06;"; } \
    > "$CASE/constant/transportProperties"
{ header dictionary turbulenceProperties; echo "simulationType laminar;"; } \
    > "$CASE/constant/turbulenceProperties"
PROBE_FUNCTIONS=""
if [ "$PROBES" = 1 ]; then
    PROBE_FUNCTIONS='
    inletPressure
    {
        type surfaceFieldValue; libs ("libfieldFunctionObjects.so");
        regionType patch; name inlet; operation areaAverage; fields (p);
        writeFields false; writeControl timeStep; writeInterval 20;
    }
    axis
    {
        type probes; libs ("libsampling.so"); writeControl timeStep; writeInterval 20;
        fields (U);
        probeLocations ((1e-7 1e-7 0.1) (1e-7 1e-7 0.2) (1e-7 1e-7 0.4));
    }'
fi
{ header dictionary controlDict
  cat <<DICT
application pisoFoam;
startFrom startTime; startTime 0; stopAt endTime; endTime $END_TIME; deltaT 5e-4;
writeControl timeStep; writeInterval $STEPS; purgeWrite 1; writeFormat binary;
writePrecision 10; timeFormat general; timePrecision 10; runTimeModifiable false;
functions
{$PROBE_FUNCTIONS
}
DICT
} > "$CASE/system/controlDict"
{ header dictionary fvSchemes
  cat <<'DICT'
ddtSchemes { default Euler; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss linear; div((nuEff*dev2(T(grad(U))))) Gauss linear; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
DICT
} > "$CASE/system/fvSchemes"
{ header dictionary fvSolution
  cat <<'DICT'
solvers
{
    p      { solver GAMG; smoother DICGaussSeidel; tolerance 1e-06; relTol 0.01; }
    pFinal { $p; relTol 0; }
    U      { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-05; relTol 0; }
}
PISO { nCorrectors 2; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }
DICT
} > "$CASE/system/fvSolution"
{ header dictionary decomposeParDict
  printf 'numberOfSubdomains %s;\nmethod simple;\nsimpleCoeffs { n (1 1 %s); delta 0.001; }\n' \
      "$RANKS" "$RANKS"
} > "$CASE/system/decomposeParDict"

stamp() { python3 -u -c 'import sys, time
for line in sys.stdin:
    sys.stdout.write("%.6f %s" % (time.perf_counter(), line))'; }
cd "$CASE"
if [ "$RANKS" -gt 1 ]; then
    decomposePar -force >/dev/null
    mpiexec --allow-run-as-root --oversubscribe -x WM_PROJECT_DIR -n "$RANKS" pisoFoam -parallel 2>&1 \
        | stamp > log.pisoFoam
else
    pisoFoam 2>&1 | stamp > log.pisoFoam
fi
# Step wall times: gaps between consecutive "ExecutionTime" lines; p iterations from the
# "Solving for p" lines of the same steps.
awk -v from="$FROM" '
    / Time = / && !/ExecutionTime/ { step++ }
    /Solving for p,/ && step > from { match($0, /No Iterations [0-9]+/); its += substr($0, RSTART + 14, RLENGTH - 14); solves++ }
    /ExecutionTime/ { if (step > from && last != "") printf "GAP %.6f\n", $1 - last; last = $1 }
    END { if (solves > 0) printf "ITS %.3f\n", its / solves }' log.pisoFoam > timing.txt
ITS=$(awk '/^ITS/ { print $2 }' timing.txt)
COUNT=$(grep -c '^GAP' timing.txt || true)
if [ "${COUNT:-0}" -eq 0 ]; then echo "PEER failed: no timed steps (see $CASE/log.pisoFoam)"; exit 1; fi
MEDIAN=$(awk '/^GAP/ { print $2 }' timing.txt | sort -g | awk -v n="$COUNT" 'NR == int(n / 2) + 1 { printf "%.3f", 1000 * $1 }')
echo "PEER ms_per_step=$MEDIAN p_iterations=$ITS steps=$COUNT"
if [ "$PROBES" = 1 ]; then
    P=$(find postProcessing/inletPressure -name 'surfaceFieldValue.dat' | head -1)
    Q=$(find postProcessing/axis -name U | head -1)
    # p is kinematic in pisoFoam: × 1000 kg/m³ for Pa.
    paste <(grep -v '^#' "$P" | awk '{ printf "%.6g %.8g\n", $1, 1000 * $2 }') \
          <(grep -v '^#' "$Q" | tr -d '()' | awk '{ printf "%.8g %.8g %.8g\n", $4, $7, $10 }') \
        > "$WORK/probes.txt"
    echo "PEER probes: $WORK/probes.txt"
fi
