find_package(CLI11 CONFIG REQUIRED)
file(GLOB DEM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dempc ${DEM_APP_SOURCES})
target_link_libraries(dempc PRIVATE dem::calibrate dem::surrogate dem::farm dem::core CLI11::CLI11
                      nlohmann_json::nlohmann_json)
if(DEM_WITH_MPI)
  target_link_libraries(dempc PRIVATE dem::distributed)
endif()
# Where the bundled data (default error bench, scenes) is found when the working directory has none.
target_compile_definitions(dempc PRIVATE DEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
