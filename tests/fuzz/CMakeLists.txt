# Fuzz targets for every parser that reads outside bytes (docs/reliability.md).
#
# Each harness is built twice:
#   - always, with the project's compiler, linked to replay_main.cpp: the
#     ctest fuzz_replay_<name> runs every file of corpus/<name>/ (seeds and
#     regression inputs), in the normal and in the sanitizer build;
#   - with -DPERSUADE_FUZZ=ON and clang, linked to libFuzzer as fuzz_<name>
#     (target persuade_fuzzers builds them all).
set(PERSUADE_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
add_custom_target(persuade_fuzzers)

function(persuade_fuzz_target name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "SOURCES;LIBS;DEFINES")
  add_executable(fuzz_replay_${name} ${arg_SOURCES} replay_main.cpp)
  target_link_libraries(fuzz_replay_${name} PRIVATE ${arg_LIBS} persuade_warnings persuade_sanitize)
  target_compile_definitions(fuzz_replay_${name} PRIVATE ${arg_DEFINES})
  add_test(NAME fuzz_replay_${name}
           COMMAND fuzz_replay_${name} ${PERSUADE_FUZZ_CORPUS}/${name})
  set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  if(PERSUADE_FUZZ)
    add_executable(fuzz_${name} ${arg_SOURCES})
    target_link_libraries(fuzz_${name} PRIVATE ${arg_LIBS} persuade_warnings persuade_sanitize)
    target_compile_definitions(fuzz_${name} PRIVATE ${arg_DEFINES})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(persuade_fuzzers fuzz_${name})
  endif()
endfunction()

persuade_fuzz_target(iscan SOURCES iscan_fuzz.cpp LIBS persuade::tracker)
persuade_fuzz_target(pupil SOURCES pupil_fuzz.cpp LIBS persuade::tracker)
foreach(format tsv csv asc)
  persuade_fuzz_target(gaze_${format} SOURCES gaze_fuzz.cpp LIBS persuade::analysis
                       DEFINES PERSUADE_FUZZ_GAZE_FORMAT=${format})
endforeach()
foreach(format ply obj off stl)
  persuade_fuzz_target(mesh_${format} SOURCES mesh_fuzz.cpp LIBS persuade::filter
                       DEFINES PERSUADE_FUZZ_MESH_FORMAT=${format})
endforeach()
persuade_fuzz_target(protocol SOURCES protocol_fuzz.cpp LIBS persuade::protocols)
persuade_fuzz_target(store SOURCES store_fuzz.cpp LIBS persuade::store)
