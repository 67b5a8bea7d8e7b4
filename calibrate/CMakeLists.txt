file(GLOB DEM_CALIBRATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(dem_calibrate ${DEM_CALIBRATE_SOURCES})
add_library(dem::calibrate ALIAS dem_calibrate)
target_include_directories(dem_calibrate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem_calibrate PUBLIC dem::core dem::surrogate dem::farm
                      PRIVATE NLopt::nlopt nlohmann_json::nlohmann_json SQLite::SQLite3)
