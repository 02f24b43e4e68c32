find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(persuade_store_fixture STATIC store_fixture.cpp)
target_include_directories(persuade_store_fixture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(persuade_store_fixture PUBLIC persuade::store PRIVATE persuade_warnings)

persuade_test(store_tests
  SOURCES
    store_errors_test.cpp
    store_export_test.cpp
    store_roundtrip_test.cpp
  LIBS persuade::store persuade_store_fixture SQLite::SQLite3 ZLIB::ZLIB
    nlohmann_json::nlohmann_json
  LABELS store)

# Forks and kills child processes at known events (no real-time bound).
persuade_test(store_crash_tests
  SOURCES store_crash_test.cpp
  LIBS persuade::store persuade_store_fixture
  LABELS "store;crash")
