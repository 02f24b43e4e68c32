cmake_minimum_required(VERSION 3.25)
project(persuade VERSION 0.1.0 LANGUAGES C CXX)

# Options are prefixed and default on only when persuade is the top-level project.
option(PERSUADE_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(PERSUADE_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(PERSUADE_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(PERSUADE_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; implies ASan+UBSan)" OFF)
option(PERSUADE_PYTHON "Build the Python module 'persuade' (pybind11; on where Python is found)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(PersuadeModule)
include(PersuadePython)  # before the modules: decides whether they are built -fPIC

# Where the workplace's shared data lives (a user's clone may not have it;
# tests that need it skip with a message).
set(PERSUADE_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Directory holding the shared meshes and statistics data")

# Modules, in dependency order. Each is one library target persuade::<module>.
set(PERSUADE_MODULES core store analysis filter tracker stimulus protocols)
foreach(module IN LISTS PERSUADE_MODULES)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

add_subdirectory(app)
if(PERSUADE_PYTHON)
  add_subdirectory(python)
endif()
include(PersuadeInstall)

if(PERSUADE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PERSUADE_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  if(NOT PERSUADE_BUILD_TESTS)
    add_subdirectory(tests/support)  # the helpers the benchmarks link
  endif()
  add_subdirectory(bench)
endif()
