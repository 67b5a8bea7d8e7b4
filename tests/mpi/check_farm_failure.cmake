# A rank that dies (SIGKILL through the MPI build's DEMPC_FARM_KILL_RANK hook) fails the whole
# job: mpirun exits non-zero and none of the outputs, nor a temporary of one, is written.
# Arguments: -DDEMPC -DMPIEXEC -DDATA -DSOURCE -DOUT.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
set(mpi ${MPIEXEC} -n 2 --oversubscribe)
set(small --particles 1500 --samples 48 --max-degree 6)
set(ENV{DEMPC_FARM_KILL_RANK} 1)
foreach(job "surrogate" "sweep" "bench")
  if(job STREQUAL "surrogate")
    set(command ${DEMPC} surrogate build ${small} --cache ${OUT}/cache/runs.sqlite
                --surrogate ${OUT}/surrogate.json)
  elseif(job STREQUAL "sweep")
    set(command ${DEMPC} sweep ${DATA}/small_sweep.json --no-plots --out-dir ${OUT}/sweep)
  else()
    set(command ${DEMPC} bench --error --sizes 500 --seeds 2 --largest-seeds 2
                --tolerances 1e-3 --explicit-seeds 0 --scene ${SOURCE}/data/scenes/ga_50.json
                --out ${OUT}/bench/eb.json --csv ${OUT}/bench/eb.csv --plot ${OUT}/bench/eb.svg)
    file(MAKE_DIRECTORY ${OUT}/bench)
  endif()
  execute_process(COMMAND ${mpi} ${command} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err TIMEOUT 300)
  if(rc EQUAL 0)
    message(FATAL_ERROR "${job}: the job succeeded although rank 1 was killed\n${err}")
  endif()
  string(FIND "${err}" "killed by DEMPC_FARM_KILL_RANK" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${job}: rank 1 was not killed (exit ${rc}):\n${err}")
  endif()
endforeach()
# (The cache keeps the whole entries rank 0 stored, and the packing it saved next to them.)
file(GLOB_RECURSE written RELATIVE ${OUT} ${OUT}/surrogate.json ${OUT}/sweep/* ${OUT}/bench/*
     ${OUT}/*tmp*)
if(written)
  message(FATAL_ERROR "a failed job wrote: ${written}")
endif()

# What the killed build left in the cache is whole entries only: a later serial build uses it.
unset(ENV{DEMPC_FARM_KILL_RANK})
execute_process(COMMAND ${DEMPC} surrogate build ${small} --cache ${OUT}/cache/runs.sqlite
                --surrogate ${OUT}/surrogate.json RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS ${OUT}/surrogate.json)
  message(FATAL_ERROR "the cache of the killed job is unusable (exit ${rc}):\n${err}")
endif()
