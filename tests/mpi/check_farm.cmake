# Serial and `mpirun -n 2` runs of surrogate build, batch and sweep on small inputs write the same
# files, bit for bit except wall times (compare_outputs.py; summary.txt byte for byte), and so do
# those of bench --error but for what it measures of the machine (times, peak memory:
# compare_error_bench.py). A 2-rank build with a run cache leaves every evaluation in it: rank 0
# stored the other rank's results.
# Arguments: -DDEMPC -DMPIEXEC -DDATA -DSOURCE -DCOMPARE -DOUT.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT}/serial ${OUT}/ranks ${OUT}/bench_serial ${OUT}/bench_ranks)
include(${CMAKE_CURRENT_LIST_DIR}/../apps/helpers.cmake)
set(mpi ${MPIEXEC} -n 2 --oversubscribe)
set(small --particles 1500 --samples 48 --max-degree 6)

foreach(mode serial ranks)
  set(launch "")
  if(mode STREQUAL "ranks")
    set(launch ${mpi})
  endif()
  set(o ${OUT}/${mode})
  run(0 ${launch} ${DEMPC} surrogate build ${small} --no-cache --surrogate ${o}/surrogate.json)
  if(mode STREQUAL "ranks")  # the points were shared: rank 0 computed half of them
    require_text("${last_error}" "24 DEM evaluations (24 computed, 0 from cache) on rank 0 of 2")
  endif()
  # One phase is out of reach: every rank must agree on the exit status 2.
  run(2 ${launch} ${DEMPC} batch ${DATA}/batch_phases.json ${small} --no-cache
      --surrogate ${o}/surrogate.json --table ${o}/table.json --out ${o}/batch.json)
  run(0 ${launch} ${DEMPC} sweep ${DATA}/small_sweep.json --no-plots --out-dir ${o}/sweep)
  # Three packings (N 500 seeds 1 and 2, N 1000 seed 1; the explicit path at 500 seed 1): rank 1
  # measures the second, so the rows merge the ranks' seeds.
  set(b ${OUT}/bench_${mode})
  run(0 ${launch} ${DEMPC} bench --error --sizes 500,1000 --seeds 2 --largest-seeds 1
      --tolerances 1e-3,1e-6 --explicit-sizes 500 --explicit-seeds 1
      --scene ${SOURCE}/data/scenes/ga_50.json --out ${b}/eb.json --csv ${b}/eb.csv
      --plot ${b}/eb.svg)
endforeach()
find_program(PYTHON NAMES python3 REQUIRED)
run(0 ${PYTHON} ${COMPARE} ${OUT}/serial ${OUT}/ranks)
require_text("${last_output}" "5 files compared, 0 differ")
file(READ ${OUT}/bench_ranks/eb.json bench)
string(JSON ranks GET "${bench}" machine ranks)
if(NOT ranks EQUAL 2)
  message(FATAL_ERROR "bench --error under mpirun -n 2 ran on ${ranks} rank(s)")
endif()
run(0 ${PYTHON} ${CMAKE_CURRENT_LIST_DIR}/compare_error_bench.py ${OUT}/bench_serial/eb.json
    ${OUT}/bench_serial/eb.csv ${OUT}/bench_ranks/eb.json ${OUT}/bench_ranks/eb.csv)
require_text("${last_output}" "26 settings compared, 0 differences")
run(0 ${DEMPC} bench --target-error 5% --error-bench ${OUT}/bench_ranks/eb.json)  # reads back
file(READ ${OUT}/serial/sweep/summary.txt a)
file(READ ${OUT}/ranks/sweep/summary.txt b)
if(NOT a STREQUAL b)
  message(FATAL_ERROR "sweep summary.txt differs between 1 and 2 ranks")
endif()

# The single writer: 2 ranks fill a cache, then a serial rebuild finds all 48 evaluations in it.
run(0 ${mpi} ${DEMPC} surrogate build ${small} --cache ${OUT}/cache/runs.sqlite
    --surrogate ${OUT}/cached.json)
run(0 ${DEMPC} surrogate build ${small} --cache ${OUT}/cache/runs.sqlite
    --surrogate ${OUT}/cached.json --rebuild-surrogate)
require_text("${last_error}" "48 DEM evaluations (0 computed, 48 from cache)")
