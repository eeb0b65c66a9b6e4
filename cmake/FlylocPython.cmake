# FLYLOC_PYTHON: the `flyloc` Python module (python/, docs/python.md). On by default when its Debian
# packages are found (python3-dev, python3-numpy, pybind11-dev; scripts/install-deps.sh), off by
# default in sanitizer and fuzz builds (an instrumented extension does not load into an
# uninstrumented python3). When on, every static library is compiled as position-independent code,
# which the shared extension needs.
set(_flyloc_python_found OFF)
set(_flyloc_python_searched OFF)
if(NOT DEFINED FLYLOC_PYTHON OR FLYLOC_PYTHON)
  set(_flyloc_python_searched ON)
  # Debian's numpy and pybind11 belong to Debian's interpreter: prefer it to a python3 that comes
  # first on PATH (pyenv, a locally built one) unless the interpreter is chosen explicitly.
  if(NOT DEFINED Python3_EXECUTABLE AND NOT DEFINED Python3_ROOT_DIR AND EXISTS /usr/bin/python3)
    set(Python3_ROOT_DIR /usr)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
  if(Python3_FOUND)
    find_package(pybind11 2.10 CONFIG QUIET)
    if(pybind11_FOUND)
      set(_flyloc_python_found ON)
    endif()
  endif()
endif()
if(FLYLOC_SANITIZE OR FLYLOC_FUZZ)
  set(_flyloc_python_found OFF)
endif()
option(FLYLOC_PYTHON "Build the flyloc Python module (python/, docs/python.md)" ${_flyloc_python_found})
if(FLYLOC_PYTHON)
  if(NOT Python3_FOUND OR NOT pybind11_FOUND)
    message(FATAL_ERROR "FLYLOC_PYTHON needs python3-dev, python3-numpy and pybind11-dev "
                        "(scripts/install-deps.sh); or configure with -DFLYLOC_PYTHON=OFF")
  endif()
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  message(STATUS "flyloc Python module: on (${Python3_EXECUTABLE}, pybind11 ${pybind11_VERSION})")
elseif(_flyloc_python_searched AND NOT _flyloc_python_found AND NOT FLYLOC_SANITIZE AND NOT FLYLOC_FUZZ
       AND "$ENV{CI}" STREQUAL "true")
  # CI installs the packages (make deps): a module quietly left out would skip its tests there.
  message(FATAL_ERROR "CI=true: the flyloc Python module's packages (python3-dev, python3-numpy, pybind11-dev) "
                      "were not found; run scripts/install-deps.sh")
elseif(_flyloc_python_searched AND NOT _flyloc_python_found AND NOT FLYLOC_SANITIZE AND NOT FLYLOC_FUZZ)
  message(STATUS "flyloc Python module: off (python3-dev, python3-numpy and pybind11-dev not all found)")
endif()
