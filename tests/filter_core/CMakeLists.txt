find_package(nlohmann_json REQUIRED)
find_package(OpenMesh QUIET)
persuade_test(filter_core_tests
  SOURCES
    mesh_io_test.cpp
    curvature_test.cpp
    neighbors_test.cpp
    subdivision_test.cpp
    saliency_test.cpp
    procedural_test.cpp
    cli_test.cpp
  LIBS persuade::filter nlohmann_json::nlohmann_json
  LABELS filter)
if(TARGET OpenMeshCore)
  # OpenMesh is the independent reference our readers are compared with.
  target_link_libraries(filter_core_tests PRIVATE OpenMeshCore)
  target_compile_definitions(filter_core_tests PRIVATE PERSUADE_HAVE_OPENMESH=1)
endif()
