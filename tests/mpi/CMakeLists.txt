# The MPI task farm (DEM_WITH_MPI only, label mpi): `mpirun -n 2 dempc ...` writes bitwise the
# outputs of the serial run (bench --error: but for its times and peak memory), rank 0 alone writes the run cache, and a rank that dies fails the job
# with nothing written.
add_test(NAME mpi_farm_matches_serial
         COMMAND ${CMAKE_COMMAND} -DDEMPC=$<TARGET_FILE:dempc> -DMPIEXEC=${DEM_MPIEXEC}
                 -DDATA=${PROJECT_SOURCE_DIR}/tests/apps/data -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DCOMPARE=${PROJECT_SOURCE_DIR}/tests/tools/compare_outputs.py
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/farm
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_farm.cmake)
add_test(NAME mpi_farm_rank_failure
         COMMAND ${CMAKE_COMMAND} -DDEMPC=$<TARGET_FILE:dempc> -DMPIEXEC=${DEM_MPIEXEC}
                 -DDATA=${PROJECT_SOURCE_DIR}/tests/apps/data -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/farm_failure
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_farm_failure.cmake)
# Two ranks of one thread each: the 2-core CI machine is not oversubscribed by the test itself.
# mpirun refuses to run as root unless told (CI containers often are root).
set(mpi_environment OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive OMPI_ALLOW_RUN_AS_ROOT=1
                    OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
set_tests_properties(mpi_farm_matches_serial mpi_farm_rank_failure
                     PROPERTIES LABELS mpi TIMEOUT 600 RUN_SERIAL TRUE
                                ENVIRONMENT "${mpi_environment}")

# The PETSc static solve against the threaded one on 1 and 2 ranks.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME mpi_petsc_solve
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_petsc_solve.py
                 --dempc $<TARGET_FILE:dempc> --mpirun ${MPIEXEC_EXECUTABLE})
set_tests_properties(mpi_petsc_solve PROPERTIES LABELS mpi TIMEOUT 600
                                                ENVIRONMENT "${mpi_environment}")
