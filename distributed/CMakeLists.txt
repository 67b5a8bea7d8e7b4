# The distributed static engine: PETSc over MPI (only with -DDEM_WITH_MPI=ON).
add_library(dem_distributed STATIC petsc_session.cpp petsc_decomposition.cpp petsc_energy_stop.cpp
                                   petsc_shell_operator.cpp petsc_static_solver.cpp
                                   distributed_network.cpp distributed_topology.cpp
                                   distributed_homogenization.cpp)
add_library(dem::distributed ALIAS dem_distributed)
target_link_libraries(dem_distributed PUBLIC dem::core PkgConfig::PETSC MPI::MPI_CXX)
target_compile_definitions(dem_distributed PUBLIC DEM_WITH_MPI=1)
