# Whether the Python module is built: DEM_PYTHON_MODULE, and DEM_PYTHON_WHY_NOT when it is not.
# DEM_BUILD_PYTHON AUTO builds it when pybind11 and the Python headers are found (on Debian 12:
# python3-pybind11 and python3-dev, which .ci/install installs); ON requires them.
set(DEM_PYTHON_MODULE OFF)
set(DEM_PYTHON_WHY_NOT "")
set(DEM_PYTHON_REQUIRED OFF)
string(TOUPPER "${DEM_BUILD_PYTHON}" dem_python_choice)
if(NOT dem_python_choice STREQUAL "AUTO" AND DEM_BUILD_PYTHON)
  set(DEM_PYTHON_REQUIRED ON)
endif()
if(NOT dem_python_choice STREQUAL "AUTO" AND NOT DEM_BUILD_PYTHON)
  set(DEM_PYTHON_WHY_NOT "DEM_BUILD_PYTHON=OFF")
elseif(DEM_SANITIZE OR DEM_FUZZ)
  # An instrumented extension cannot be loaded by the uninstrumented python3.
  set(DEM_PYTHON_WHY_NOT "not built with DEM_SANITIZE or DEM_FUZZ")
elseif(NOT DEM_BUILD_APPS)
  set(DEM_PYTHON_WHY_NOT "it reuses the report code of apps/, off with DEM_BUILD_APPS=OFF")
else()
  # The packages .ci/install installs (pybind11, NumPy, pytest) belong to Debian's interpreter. A
  # pyenv or venv python3 ahead of it in PATH lacks them, so the module would build but its tests
  # would skip: take Debian's unless the user named an interpreter.
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    find_program(dem_path_python3 python3 NO_CACHE)
    execute_process(COMMAND ${dem_path_python3} -c "import numpy, pybind11"
                    RESULT_VARIABLE dem_path_python_rc OUTPUT_QUIET ERROR_QUIET)
    execute_process(COMMAND /usr/bin/python3 -c "import numpy, pybind11"
                    RESULT_VARIABLE dem_debian_python_rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT dem_path_python_rc EQUAL 0 AND dem_debian_python_rc EQUAL 0)
      message(STATUS "${dem_path_python3} lacks NumPy or pybind11; using /usr/bin/python3")
      set(Python3_EXECUTABLE /usr/bin/python3)
    endif()
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(NOT Python3_FOUND)
    set(DEM_PYTHON_WHY_NOT "python3 with its headers not found (Debian 12: apt-get install python3-dev)")
  elseif(NOT pybind11_FOUND)
    set(DEM_PYTHON_WHY_NOT "pybind11 not found (Debian 12: apt-get install python3-pybind11)")
  else()
    set(DEM_PYTHON_MODULE ON)
  endif()
endif()
if(DEM_PYTHON_MODULE)
  # The module needs NumPy at run time; a python3 without it (a pyenv or venv ahead of Debian's
  # in PATH) builds the module but can neither use nor test it.
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy" RESULT_VARIABLE dem_numpy_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT dem_numpy_rc EQUAL 0)
    message(WARNING "${Python3_EXECUTABLE} has no NumPy: the Python tests will be skipped. "
                    "Install python3-numpy or pass -DPython3_EXECUTABLE=/usr/bin/python3")
  endif()
  message(STATUS "dempc Python module: ON (pybind11 ${pybind11_VERSION}, Python ${Python3_VERSION}); "
                 "import with PYTHONPATH=${CMAKE_BINARY_DIR}/python")
elseif(DEM_PYTHON_REQUIRED)
  message(FATAL_ERROR "DEM_BUILD_PYTHON=ON, but the Python module cannot be built: ${DEM_PYTHON_WHY_NOT}")
else()
  message(STATUS "dempc Python module: OFF (${DEM_PYTHON_WHY_NOT})")
endif()
