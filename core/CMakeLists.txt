find_package(OpenSSL REQUIRED COMPONENTS Crypto)

persuade_module(core
  SOURCES
    src/atomic_output.cpp
    src/camera.cpp
    src/clock.cpp
    src/display.cpp
    src/error.cpp
    src/gaze.cpp
    src/method.cpp
    src/roi_spec.cpp
    src/text.cpp
    src/vec.cpp
    src/version.cpp
  PRIVATE_DEPS OpenSSL::Crypto)
