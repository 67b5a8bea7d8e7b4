file(GLOB DEM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dempc ${DEM_APP_SOURCES})
target_link_libraries(dempc PRIVATE dem::core dem::calibrate dem::surrogate nlohmann_json::nlohmann_json)
