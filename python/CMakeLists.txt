# The Python package `persuade` (docs/python.md): the extension module
# persuade._persuade (pybind11) plus the pure-Python persuade/__init__.py,
# laid out as an importable package in <build>/python (PYTHONPATH=build/python)
# and installed to <prefix>/lib/python3/dist-packages/persuade.
pybind11_add_module(persuade_python MODULE
  src/module.cpp
  src/errors.cpp
  src/store.cpp
  src/gaze.cpp
  src/stats.cpp
  src/mesh.cpp)
target_include_directories(persuade_python PRIVATE src)
target_link_libraries(persuade_python PRIVATE persuade::store persuade::analysis persuade::filter
  persuade::protocols persuade_warnings)
target_compile_definitions(persuade_python PRIVATE PERSUADE_VERSION="${PROJECT_VERSION}")
set(package_dir ${CMAKE_CURRENT_BINARY_DIR}/persuade)
set_target_properties(persuade_python PROPERTIES
  OUTPUT_NAME _persuade
  LIBRARY_OUTPUT_DIRECTORY ${package_dir})

# The pure-Python part, copied next to the extension whenever it changes.
set(python_sources __init__.py)
foreach(file IN LISTS python_sources)
  configure_file(persuade/${file} ${package_dir}/${file} COPYONLY)
endforeach()

set(PERSUADE_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the persuade package, relative to the prefix")
install(TARGETS persuade_python LIBRARY DESTINATION ${PERSUADE_PYTHON_INSTALL_DIR}/persuade)
install(FILES persuade/__init__.py DESTINATION ${PERSUADE_PYTHON_INSTALL_DIR}/persuade)

if(PERSUADE_BUILD_TESTS)
  enable_testing()  # this folder is added before the top level enables testing
  # pytest (Debian python3-pytest) on the package as built; one ctest entry,
  # pytest's own summary line shows the Python test count.
  add_test(NAME python.pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PERSUADE_EXE=$<TARGET_FILE:persuade>;PERSUADE_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    LABELS "python" TIMEOUT 1800)
endif()
