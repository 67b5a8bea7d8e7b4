#!/usr/bin/env bash
# Side-by-side benchmark of the static solvers on random packings of N spheres, one table:
# threaded SSOR-CG (2 threads), then PETSc runs "solver:ranks" from $BENCH_RUNS (default CG +
# GAMG and matrix-free CG + SSOR per rank, petsc-shell, on 1 and 2 ranks; add petsc-hypre:2 for
# BoomerAMG), 2 / ranks OpenMP threads per rank, unbound (mpirun binds a rank to one core by
# default, which would put a 1-rank run's two threads on one core).
# Usage: tests/tools/bench_distributed.sh DEMPC [N ...]   (an MPI build of dempc; default 200000)
# Per run: iterations, set-up (operator build; PETSc: + matrix assembly or shell set-up |
# preconditioner set-up), solve time, peak RSS summed over the ranks per sphere. Packings are
# generated once (dempc pack, timed) and kept in ${BENCH_DIR:-/tmp/dempc_bench}. Tolerance 1e-5 on C (see README "Running on a cluster").
set -euo pipefail
dempc=$(realpath "$1"); shift
sizes=("${@:-200000}")
read -r -a runs <<<"${BENCH_RUNS:-petsc-gamg:1 petsc-gamg:2 petsc-shell:1 petsc-shell:2}"
dir=${BENCH_DIR:-/tmp/dempc_bench}
mkdir -p "$dir"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$3"; }
echo "machine: $(nproc) cores, $(free -g | awk '/Mem/{print $2}') GB; load: $(uptime | sed 's/.*load/load/')"
printf "%-9s %-22s %5s %9s %9s %9s %8s %9s\n" N solver ranks iters setup_s solve_s peak_GB B/sphere
for n in "${sizes[@]}"; do
  packing=$dir/random_${n}.bin
  if [[ ! -f $packing ]]; then
    start=$(date +%s.%N)
    "$dempc" pack --particles "$n" --seed 1 --format binary --out "$packing" >/dev/null 2>&1
    echo "pack $n: $(echo "$(date +%s.%N) - $start" | bc) s" >&2
  fi
  scene=$dir/scene_${n}.json
  cat >"$scene" <<JSON
{"format": "dempc-scene", "version": 1, "units": "SI", "packing": {"file": "random_${n}.bin"},
 "bonding": {"gap_ratio": 0.4}, "materials": {"glass": {"E_star": 1.0e11, "K_star": 5.6}},
 "matrix": "glass", "solver": {"type": "static", "tolerance": 1e-5, "load_cases": "all"}}
JSON
  # Threaded: timings and iterations from the result, peak RSS from time(1).
  /usr/bin/time -f "%M" -o "$dir/time.txt" "$dempc" run "$scene" --out "$dir/threaded.json" 2>/dev/null
  kb=$(tail -1 "$dir/time.txt")
  read -r its setup solve < <(json "" "d['solver']['iterations'], d['timings']['setup'], d['timings']['solve']" "$dir/threaded.json" | tr -d '(),')
  printf "%-9s %-22s %5s %9s %9.2f %9.2f %8.2f %9.0f\n" "$n" "threaded SSOR-CG" 1 "$its" "$setup" "$solve" \
    "$(echo "$kb/1048576" | bc -l)" "$(echo "$kb*1024/$n" | bc -l)"
  for run in "${runs[@]}"; do
    solver=${run%%:*} ranks=${run##*:}
    OMP_NUM_THREADS=$((2 / ranks)) mpirun --oversubscribe --bind-to none -n "$ranks" "$dempc" run "$scene" \
      --solver "$solver" --out "$dir/$solver.json" 2>"$dir/$solver.err" || { echo "$run failed" >&2; continue; }
    line=$(grep '^petsc:' "$dir/$solver.err")
    # "petsc: R ranks, PC, N spheres: assembly A s, preconditioner set-up S s, solve T s,
    #  iterations per case i1 .. i6, peak RSS X MB max per rank, Y MB all ranks"
    assembly=$(sed -E 's/.*assembly ([0-9.]+) s.*/\1/' <<<"$line")
    pcsetup=$(sed -E 's/.*set-up ([0-9.]+) s.*/\1/' <<<"$line")
    solve=$(sed -E 's/.*solve ([0-9.]+) s.*/\1/' <<<"$line")
    its=$(sed -E 's/.*per case ([0-9 ]+),.*/\1/' <<<"$line" | tr ' ' '\n' | sort -n | tail -1)
    mb=$(sed -E 's/.*, ([0-9.]+) MB all ranks.*/\1/' <<<"$line")
    opsetup=$(json "" "d['timings']['setup']" "$dir/$solver.json")
    printf "%-9s %-22s %5s %9s %9s %9.2f %8.2f %9.0f\n" "$n" "$solver" "$ranks" "$its" \
      "$(printf '%.2f+%.2f|%.2f' "$opsetup" "$assembly" "$pcsetup")" "$solve" \
      "$(echo "$mb/1024" | bc -l)" "$(echo "$mb*1048576/$n" | bc -l)"
  done
done
echo "load at the end: $(uptime | sed 's/.*load/load/')"
