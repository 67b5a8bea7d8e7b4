# dempc: DEM periodic-cell toolkit for elastic homogenization and calibration of bonded-particle models.
cmake_minimum_required(VERSION 3.18)
project(dempc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEM_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DEM_BUILD_APPS "Build the dempc program" ON)
option(DEM_USE_OPENMP "Parallelise the core with OpenMP" ON)
option(DEM_NATIVE "Optimise for this machine's CPU (-march=native); the binary is then not portable" OFF)
option(DEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DEM_FUZZ "Build the libFuzzer target for the JSON loaders (needs clang)" OFF)
set(DEM_BUILD_PYTHON AUTO CACHE STRING
    "Build the dempc Python module: AUTO (when pybind11 and the Python headers are found), ON, OFF")
set_property(CACHE DEM_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
include(cmake/mpi.cmake)  # DEM_WITH_MPI, OFF by default
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
if(DEM_USE_OPENMP)
  find_package(OpenMP REQUIRED)
endif()

add_compile_options($<$<CXX_COMPILER_ID:GNU,Clang>:-Wall$<SEMICOLON>-Wextra$<SEMICOLON>-Wpedantic>)
if(DEM_NATIVE)
  add_compile_options(-march=native)
endif()
if(DEM_FUZZ)
  # Instrument every library for coverage-guided fuzzing, with the memory/UB checks on.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# The version string that cache keys and saved files carry.
add_compile_definitions(DEM_VERSION="${PROJECT_VERSION}")

add_subdirectory(core)
add_subdirectory(farm)
if(DEM_WITH_MPI)
  include(cmake/petsc.cmake)  # the distributed/ library, dem::distributed
endif()
add_subdirectory(surrogate)
add_subdirectory(calibrate)
if(DEM_BUILD_APPS)
  add_subdirectory(apps)
endif()
include(cmake/python_module.cmake)  # sets DEM_PYTHON_MODULE and DEM_PYTHON_WHY_NOT
if(DEM_PYTHON_MODULE)
  add_subdirectory(python)
endif()
if(DEM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(DEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
