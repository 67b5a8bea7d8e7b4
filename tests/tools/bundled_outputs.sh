#!/usr/bin/env bash
# Runs dempc on every bundled scene, sweep, calibration and batch and keeps the JSON/CSV outputs,
# so two builds can be compared with compare_outputs.py (a refactor must leave them bitwise equal).
# Usage: tests/tools/bundled_outputs.sh DEMPC OUTDIR   (about 90 s on 2 cores)
set -u
if [ $# -ne 2 ]; then echo "usage: $0 DEMPC OUTDIR" >&2; exit 2; fi
B=$(realpath "$1"); O=$(realpath -m "$2")
if [ -e "$O" ] && [ -n "$(ls -A "$O")" ]; then echo "$O exists and is not empty" >&2; exit 2; fi
mkdir -p "$O"; cd "$(dirname "$0")/../.."
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-2}
for s in glass_20k random_2k_generated; do "$B" run data/scenes/$s.json --out "$O"/run_$s.json >"$O"/run_$s.txt 2>&1; echo "run $s $?"; done
for s in ga_50 ga_50_inline ga_50_paper_rule gp_30 gp_30_inline; do "$B" homogenize data/scenes/$s.json --all-rules --fbc --out "$O"/hom_$s.json >"$O"/hom_$s.txt 2>&1; echo "hom $s $?"; done
"$B" sweep data/sweeps/paper.json --out-dir "$O"/sweep --no-plots --fbc >"$O"/sweep.txt 2>&1; echo "sweep $?"
"$B" calibrate --name glass --E 78e9 --nu 0.206 --packing data/packings/random_20k_seed1.json --no-cache --table "$O"/cal_table.json --out "$O"/cal.json >"$O"/cal.txt 2>&1; echo "cal $?"
"$B" calibrate --phases data/calibrations/paper_phases.json --packing data/packings/random_20k_seed1.json --no-cache --free-gap --out "$O"/cal_free.json >"$O"/cal_free.txt 2>&1; echo "calfree $?"
mkdir -p "$O"/b; cp -r data/calibrations/surrogates "$O"/b/
"$B" batch data/phases/ceramics.json --packing data/packings/random_20k_seed1.json --no-cache --table "$O"/b/table.json --out "$O"/batch.json >"$O"/batch.txt 2>&1; echo "batch $?"
"$B" continuum data/scenes/ga_50.json --resolution 32 48 --out "$O"/cont.json >"$O"/cont.txt 2>&1; echo "cont $?"
