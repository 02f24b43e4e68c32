find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(Threads REQUIRED)

persuade_module(core
  SOURCES
    src/atomic_output.cpp
    src/camera.cpp
    src/data_files.cpp
    src/clock.cpp
    src/display.cpp
    src/error.cpp
    src/gaze.cpp
    src/method.cpp
    src/precision.cpp
    src/roi_spec.cpp
    src/text.cpp
    src/vec.cpp
    src/version.cpp
  PUBLIC_DEPS Threads::Threads
  PRIVATE_DEPS OpenSSL::Crypto)

# Shipped run-time data (data/): found in the source tree by a build, in
# <prefix>/share/persuade once installed (core/include/persuade/core/data_files.hpp).
set_source_files_properties(src/data_files.cpp PROPERTIES
  COMPILE_DEFINITIONS "PERSUADE_SOURCE_DATA_DIR=\"${PROJECT_SOURCE_DIR}/data\"")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION share/persuade)
