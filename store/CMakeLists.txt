# The recording store: SQLite file of a study's sessions, samples and
# messages, its reader, and the BIDS and CSV exports (docs/store.md).
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json REQUIRED)

persuade_module(store
  SOURCES
    src/export_bids.cpp
    src/export_common.cpp
    src/export_csv.cpp
    src/fault_vfs.cpp
    src/recording_store.cpp
    src/records.cpp
    src/sqlite.cpp
    src/store_reader.cpp
  PUBLIC_DEPS persuade::core
  PRIVATE_DEPS SQLite::SQLite3 ZLIB::ZLIB nlohmann_json::nlohmann_json)
