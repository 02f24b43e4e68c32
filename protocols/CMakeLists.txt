# persuade::protocols: study protocol files, counterbalanced trial orders and
# (with the tracker, stimulus and store) the session runner.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)

persuade_module(protocols
  SOURCES
    src/orders.cpp
    src/protocol.cpp
    src/toml_section.cpp
  PUBLIC_DEPS persuade::core
  PRIVATE_DEPS PkgConfig::TOMLPLUSPLUS)
