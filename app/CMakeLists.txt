find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_executable(persuade)
include(sources.cmake)
target_link_libraries(persuade PRIVATE persuade::core CLI11::CLI11 nlohmann_json::nlohmann_json
  persuade_warnings persuade_sanitize)
foreach(module IN ITEMS store analysis filter tracker stimulus protocols)
  if(TARGET persuade_${module})
    target_link_libraries(persuade PRIVATE persuade::${module})
  endif()
endforeach()

# The executable finds the shipped data relative to its own prefix
# (bin/../share/persuade, core/include/persuade/core/data_files.hpp).
install(TARGETS persuade RUNTIME DESTINATION bin)
