# The rank farm: one interface; MPI ranks with DEM_WITH_MPI, otherwise the one process itself.
if(DEM_WITH_MPI)
  add_library(dem_farm mpi_farm.cpp session_end.cpp)
  target_link_libraries(dem_farm PUBLIC MPI::MPI_CXX)
  target_compile_definitions(dem_farm PUBLIC DEM_WITH_MPI)
  if(TARGET OpenMP::OpenMP_CXX)
    target_link_libraries(dem_farm PRIVATE OpenMP::OpenMP_CXX)  # the binding check counts threads
  endif()
else()
  add_library(dem_farm serial_farm.cpp session_end.cpp)
endif()
add_library(dem::farm ALIAS dem_farm)
target_include_directories(dem_farm PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_features(dem_farm PUBLIC cxx_std_17)
