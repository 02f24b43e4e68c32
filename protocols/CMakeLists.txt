# persuade::protocols: study protocol files, counterbalanced trial orders and
# (with the tracker, stimulus and store) the session runner.
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json REQUIRED)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)

persuade_module(protocols
  SOURCES
    src/check.cpp
    src/mesh_source.cpp
    src/orders.cpp
    src/protocol.cpp
    src/region_file.cpp
    src/session.cpp
    src/stimuli.cpp
    src/toml_section.cpp
  PUBLIC_DEPS persuade::core persuade::filter
  PRIVATE_DEPS persuade::stimulus persuade::tracker PkgConfig::TOMLPLUSPLUS nlohmann_json::nlohmann_json)
