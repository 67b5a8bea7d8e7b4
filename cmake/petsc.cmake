# PETSc for the distributed static engine (distributed/), found through pkg-config; included only
# with -DDEM_WITH_MPI=ON, so the default build never needs it. MPI itself: cmake/mpi.cmake.
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc>=3.18)
if(NOT TARGET MPI::MPI_CXX)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
add_subdirectory(${PROJECT_SOURCE_DIR}/distributed ${PROJECT_BINARY_DIR}/distributed)
