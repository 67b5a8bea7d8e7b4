# The MPI build (-DDEM_WITH_MPI=ON): `mpirun -n K dempc ...` farms a job's evaluations over the
# ranks (farm/). OFF by default: the default build needs no MPI and behaves as before.
option(DEM_WITH_MPI "Build the MPI task farm and the PETSc static solve (needs MPI and PETSc)" OFF)
if(DEM_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  # Where ctest finds mpirun for the tests labelled mpi.
  set(DEM_MPIEXEC ${MPIEXEC_EXECUTABLE})
endif()
