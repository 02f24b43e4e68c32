// Fuzz target: the recording store reader (store/store_reader.hpp) on
// a database file image. The bytes are written to a file (in /dev/shm when
// it exists) and opened the way `persuade store info`, `persuade analyze`,
// `persuade export` and `persuade run --resume` open a store, then every
// read those commands make is run.
//
// Invariants: opening either works or raises a persuade::Error naming the
// file (never another exception, never a crash); each read either works or
// raises such an error; complete_trials() has at most one record per
// (subject, position); samples come back in time order. A store has a
// writer, but the reader cannot read a file the writer did not write
// through SQLite, so the round trip is checked by the store tests instead.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <utility>

#include "fuzz_support.hpp"
#include "persuade/store/store_reader.hpp"

using namespace persuade;
using namespace persuade::store;

namespace {

std::filesystem::path scratch_file() {
  const std::filesystem::path shm = "/dev/shm";
  const std::filesystem::path dir =
      std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
  return dir / ("persuade-store-fuzz-" + std::to_string(::getpid()) + ".sqlite");
}

void read_everything(const StoreReader& reader) {
  (void)reader.study();
  (void)reader.counts();
  for (const SubjectRecord& subject : reader.subjects()) {
    (void)reader.subject(subject.code);
    (void)reader.first_unfinished_position(subject.code);
  }
  for (const SessionRecord& session : reader.sessions()) {
    const GazeTrace trace = reader.samples(session.id);
    for (std::size_t i = 1; i < trace.size(); ++i)
      PERSUADE_FUZZ_CHECK(trace.time_us[i] >= trace.time_us[i - 1]);
    (void)reader.sample_count(session.id);
    (void)reader.messages(session.id);
    (void)reader.calibrations(session.id);
    (void)reader.validations(session.id);
  }
  for (const TrialRecord& trial : reader.trial_attempts()) (void)reader.trial_samples(trial);
  std::set<std::pair<std::string, int>> seen;
  for (const TrialRecord& trial : reader.complete_trials(true))
    PERSUADE_FUZZ_CHECK(seen.insert({trial.subject_code, trial.position}).second);
  (void)reader.integrity_check();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = scratch_file();
  const std::string name = file.string();
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    std::filesystem::remove(name + suffix);
  {
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const StoreReader reader(file);
    read_everything(reader);
  } catch (const Error& e) {
    fuzz::check_error_names_source(e, name);
  }
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    std::filesystem::remove(name + suffix);
  return 0;
}
