# persuade::protocols: study protocol files, counterbalanced trial orders and
# (with the tracker, stimulus and store) the session runner.
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs saliency)
pkg_check_modules(TOMLPLUSPLUS REQUIRED IMPORTED_TARGET tomlplusplus)

persuade_module(protocols
  SOURCES
    src/attention_metrics.cpp
    src/check.cpp
    src/mesh_source.cpp
    src/observe.cpp
    src/observer.cpp
    src/observer_maps.cpp
    src/orders.cpp
    src/predict.cpp
    src/protocol.cpp
    src/region_file.cpp
    src/saliency_change.cpp
    src/session.cpp
    src/stimuli.cpp
    src/toml_section.cpp
    src/viewing.cpp
    src/virtual_study.cpp
  PUBLIC_DEPS persuade::core persuade::filter persuade::analysis
  PRIVATE_DEPS persuade::store persuade::stimulus persuade::tracker PkgConfig::TOMLPLUSPLUS nlohmann_json::nlohmann_json
    opencv_core opencv_imgproc opencv_imgcodecs opencv_saliency)
# OpenCV (image saliency of the virtual observers) stays out of the public headers.
target_include_directories(persuade_protocols SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The paper's protocol compiled in (persuade demo runs from any folder).
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/kim-varshney-2008.toml PERSUADE_DEFAULT_PROTOCOL_TEXT)
configure_file(src/default_protocol.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_protocol.cpp @ONLY)
target_sources(persuade_protocols PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/default_protocol.cpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS kim-varshney-2008.toml)
