# The PETSc static solve against the threaded one on 1 and 2 ranks (label mpi; MPI builds only).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME mpi_petsc_solve
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_petsc_solve.py
                 --dempc $<TARGET_FILE:dempc> --mpirun ${MPIEXEC_EXECUTABLE})
set_tests_properties(mpi_petsc_solve PROPERTIES LABELS mpi TIMEOUT 600)
