cmake_minimum_required(VERSION 3.25)
project(sift VERSION 0.1.0 LANGUAGES C CXX)

option(SIFT_OPENMP "Parallel DEM step loop with OpenMP" ON)
option(SIFT_MPI "Spread independent cases over MPI ranks" OFF)
option(SIFT_NATIVE "Optimise for the build machine (-march=native)" ON)
option(SIFT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SIFT_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
# Warnings as errors: scripts/test.sh (and so CI) builds with it, so that a new warning fails the build
# instead of scrolling past; off by default, so that a user with another compiler version still builds.
option(SIFT_WERROR "Treat compiler warnings as errors (-Werror)" OFF)
# Sanitizer builds (docs/testing.md): the test suite under AddressSanitizer with UndefinedBehaviorSanitizer
# ("address,undefined") or under ThreadSanitizer ("thread"; the two cannot be combined). Only these two
# values are checked by scripts/test.sh, so only they are accepted.
set(SIFT_SANITIZE "" CACHE STRING "Sanitizers to build with: empty (none), address,undefined, or thread")
set_property(CACHE SIFT_SANITIZE PROPERTY STRINGS "" "address,undefined" "thread")
# The Python package (python/, docs/python.md): on by default wherever pybind11 is found (scripts/setup.sh
# installs Debian's pybind11-dev), so that a machine without it still builds everything else.
# Debian's python3 first: it is the interpreter apt installs numpy, pandas and pytest for (a pyenv or
# virtualenv python3 earlier on PATH would build an extension its own packages do not go with).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the package is built for (scripts/test.sh runs its tests)")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
# Off in sanitizer builds: an instrumented extension loads only into a python started with the sanitizer's
# run time preloaded, and those builds test the C++ (scripts/test.sh).
if(pybind11_FOUND AND Python3_FOUND AND SIFT_SANITIZE STREQUAL "")
  set(sift_python_default ON)
else()
  set(sift_python_default OFF)
endif()
option(SIFT_PYTHON "The Python package sift (pybind11 extension sift._sift; docs/python.md)" ${sift_python_default})
option(SIFT_FUZZ "libFuzzer harnesses of the input parsers in fuzz/ (clang only; scripts/fuzz.sh)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Position-independent code everywhere: the Python extension (python/) is a shared object that links the
# static libraries; the cost for the executables is nil on x86-64.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(SIFT_NATIVE)
  add_compile_options(-march=native)
endif()
if(SIFT_WERROR)
  add_compile_options(-Werror)
endif()
if(NOT SIFT_SANITIZE STREQUAL "")
  if(NOT SIFT_SANITIZE STREQUAL "address,undefined" AND NOT SIFT_SANITIZE STREQUAL "thread")
    message(FATAL_ERROR "SIFT_SANITIZE is \"${SIFT_SANITIZE}\"; allowed: \"\" (no sanitizer), "
                        "\"address,undefined\" or \"thread\"")
  endif()
  # -fno-omit-frame-pointer: whole stack traces in the reports. -fno-sanitize-recover=all: the first
  # finding ends the process with an error, so that a test fails on it (UBSan would otherwise print and
  # go on, and the test would pass). -O1 -g (after the build type's -O3/-O2, so it wins): the sanitizers'
  # usual level, fast enough for the DEM tests and still with exact line numbers. The flags go to the
  # link too: the sanitizer's run-time library is linked by the compiler driver.
  add_compile_options(-fsanitize=${SIFT_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all -O1 -g)
  add_link_options(-fsanitize=${SIFT_SANITIZE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
if(SIFT_OPENMP)
  find_package(OpenMP REQUIRED)
endif()
if(SIFT_SANITIZE STREQUAL "thread" AND SIFT_OPENMP)
  # ThreadSanitizer knows only the synchronisation it sees in instrumented code. GCC's libgomp is not
  # instrumented, so its barriers and reductions look like data races (false reports on every parallel
  # region). LLVM's OpenMP run time (libomp, which clang links) comes with Archer, an OMPT tool that tells
  # TSan about OpenMP's barriers, reductions, critical sections and tasks. So a TSan build with OpenMP is a
  # clang build, and its tests load libarcher through OMP_TOOL_LIBRARIES (tests/CMakeLists.txt).
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SIFT_SANITIZE=thread with SIFT_OPENMP=ON needs clang and LLVM's OpenMP (libomp with its "
                        "Archer tool; GCC's libgomp gives false ThreadSanitizer reports), and the C++ compiler "
                        "is ${CMAKE_CXX_COMPILER_ID}: configure with -DCMAKE_C_COMPILER=clang "
                        "-DCMAKE_CXX_COMPILER=clang++ (scripts/setup.sh installs Debian's clang and libomp-dev)")
  endif()
  # Archer lies beside the libomp that clang links (Debian: /usr/lib/llvm-14/lib, package libomp-14-dev).
  get_filename_component(sift_omp_dir "${OpenMP_omp_LIBRARY}" DIRECTORY)
  find_library(SIFT_ARCHER_LIBRARY NAMES archer HINTS "${sift_omp_dir}")
  if(NOT SIFT_ARCHER_LIBRARY)
    message(FATAL_ERROR "SIFT_SANITIZE=thread: LLVM's Archer (libarcher.so) was not found beside libomp "
                        "(${OpenMP_omp_LIBRARY}); install Debian's libomp-dev, or set SIFT_ARCHER_LIBRARY")
  endif()
  message(STATUS "ThreadSanitizer with OpenMP: the tests load ${SIFT_ARCHER_LIBRARY}")
endif()
if(SIFT_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "SIFT_MPI=ON needs an MPI library with its C++ compiler wrapper, and none was found: "
                        "run scripts/setup.sh (it installs Debian's libopenmpi-dev and openmpi-bin), or "
                        "configure with -DSIFT_MPI=OFF")
  endif()
endif()

add_subdirectory(core)
add_subdirectory(stats)
add_subdirectory(io)
add_subdirectory(dem)
foreach(lib process_models calibration report workflows)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
add_subdirectory(apps/sift)
if(SIFT_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "SIFT_PYTHON=ON needs pybind11 (Debian: pybind11-dev, installed by scripts/setup.sh), and "
                        "none was found: install it, or configure with -DSIFT_PYTHON=OFF")
  endif()
  add_subdirectory(python)
endif()

if(SIFT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SIFT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(SIFT_FUZZ)
  add_subdirectory(fuzz)
endif()

# What links what is part of the design (docs/architecture.md, "Libraries"): the vocabulary and the
# process models never reach a file format, so a model is usable, and its tests run, without HDF5, GSL or
# toml++. Checked here on every configure, so that a new link that breaks it fails at once.
function(sift_check_link_closure target)
  set(seen "")
  set(queue ${target})
  set(found "")
  while(queue)
    list(POP_FRONT queue t)
    if(t IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${t})
    if(t MATCHES "hdf5|HDF5|gsl|GSL|toml")
      list(APPEND found ${t})
    endif()
    if(NOT TARGET ${t})
      continue()
    endif()
    get_target_property(libs ${t} INTERFACE_LINK_LIBRARIES)
    if(t STREQUAL target)
      get_target_property(own ${t} LINK_LIBRARIES)
      list(APPEND libs ${own})
    endif()
    foreach(l IN LISTS libs)
      if(l)
        string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" l "${l}")
        list(APPEND queue ${l})
      endif()
    endforeach()
  endwhile()
  if(found)
    message(FATAL_ERROR "${target} links ${found}: the vocabulary and the process models must not reach HDF5, "
                        "GSL or toml++ (docs/architecture.md, \"Libraries\")")
  endif()
endfunction()
sift_check_link_closure(sift_core)
if(TARGET sift_models)
  sift_check_link_closure(sift_models)
endif()
