// `persuade tracker ...` as a user runs it.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <thread>

#include "test_support.hpp"

extern char** environ;

namespace persuade::testing {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

/// Starts persuade in the background with stdout to `out_file`.
pid_t spawn_persuade(const std::vector<std::string>& args, const std::filesystem::path& out_file) {
  std::vector<std::string> storage{PERSUADE_EXE};
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(TrackerCli, EmulateAndRecordThroughAPty) {
  TempDir dir;
  const auto link = dir / "iscan";
  // 120 records in 0.5 s; the recorder reads for 0.7 s more than that (the pty
  // buffers what is written before it opens), so the smoke test stays < 2 s.
  const pid_t emulator =
      spawn_persuade({"tracker", "emulate", "--link", link.string(), "--rate", "240", "--seconds",
                      "0.5", "--sequence-word", "3", "--json"},
                     dir / "emulator.json");
  for (int i = 0; i < 500 && !std::filesystem::is_symlink(link); ++i)
    std::this_thread::sleep_for(10ms);
  ASSERT_TRUE(std::filesystem::is_symlink(link));
  const auto r =
      run_persuade({"tracker", "record", "iscan:" + link.string() + "?rate=240&words=x,y,pupil,seq",
                    "--seconds", "1.2", "-o", (dir / "rec.tsv").string(), "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(wait_exit(emulator), 0);
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary["records"], 120);
  EXPECT_EQ(summary["sequence_missing"], 0);
  EXPECT_EQ(summary["parse_losses"], 0);
  const json emulated = json::parse(read_text(dir / "emulator.json"));
  EXPECT_EQ(emulated["records_sent"], 120);
  EXPECT_FALSE(std::filesystem::exists(link));  // the emulator removes its symlink
  const std::string tsv = read_text(dir / "rec.tsv");
  EXPECT_NE(tsv.find("index\tdevice_time_us\thost_time_us\tw0\tw1\tw2\tw3\traw_x\traw_y\tpupil\tx_"
                     "px\ty_px\tflags\n"),
            std::string::npos);
}

/// The line "KEY VALUE" of a `key value` summary in `text`, or "".
std::string summary_value(const std::string& text, const std::string& key) {
  const auto at = text.find(key + " ");
  if (at == std::string::npos || (at > 0 && text[at - 1] != '\n')) return "";
  const auto from = at + key.size() + 1;
  return text.substr(from, text.find('\n', from) - from);
}

// The Gazepoint emulator on a free TCP port, found by `tracker list`,
// recorded by `tracker record`: every record it sent is in the file once,
// in order (its counter is the sample index). A smoke test under 2 s.
TEST(TrackerCli, EmulateListAndRecordGazepointOverTcp) {
  TempDir dir;
  const pid_t emulator = spawn_persuade({"tracker", "emulate", "--protocol", "gazepoint", "--port",
                                         "0", "--rate", "150", "--seconds", "0.6"},
                                        dir / "emulator.txt");
  std::string uri;
  for (int i = 0; i < 500 && uri.empty(); ++i) {
    uri = summary_value(read_text(dir / "emulator.txt"), "uri");
    if (uri.empty()) std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(uri.rfind("gazepoint://127.0.0.1:", 0), 0u) << uri;
  const std::string port = uri.substr(uri.rfind(':') + 1);
  const auto list = run_persuade({"tracker", "list", "--gazepoint-port", port, "--json"});
  ASSERT_EQ(list.exit_status, 0) << list.err;
  const json found = json::parse(list.out)["network"];
  ASSERT_EQ(found.size(), 1u) << list.out;
  EXPECT_EQ(found[0]["uri"], uri);
  EXPECT_EQ(found[0]["model"], "GP3HD");
  const auto r = run_persuade(
      {"tracker", "record", uri, "--seconds", "1.2", "-o", (dir / "rec.tsv").string(), "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(wait_exit(emulator), 0);
  const json summary = json::parse(r.out);
  const std::string emulated = read_text(dir / "emulator.txt");
  EXPECT_EQ(summary_value(emulated, "records_sent"), "90");
  EXPECT_EQ(summary["records"], 90);
  EXPECT_EQ(summary["nominal_rate_hz"], 150.0);
  EXPECT_EQ(summary["sequence_missing"], 0);
  EXPECT_EQ(summary["parse_losses"], 0);
  // Rows: index = counter - first counter, consecutive.
  const std::string tsv = read_text(dir / "rec.tsv");
  std::int64_t rows = 0, expected_index = 0;
  for (std::size_t at = 0; (at = tsv.find('\n', at)) != std::string::npos; ++at) {
    const std::size_t begin = at + 1;
    if (begin >= tsv.size() || tsv[begin] == '#' || tsv.compare(begin, 5, "index") == 0) continue;
    EXPECT_EQ(std::stoll(tsv.substr(begin, tsv.find('\t', begin) - begin)), expected_index++);
    ++rows;
  }
  EXPECT_EQ(rows, 90);
}

// `tracker emulate --protocol pupil` + `tracker list` + `tracker record
// pupil://...`: every gaze the emulator published is a row, once, in order.
TEST(TrackerCli, EmulateListAndRecordPupilOverZeroMq) {
  TempDir dir;
  const pid_t emulator = spawn_persuade({"tracker", "emulate", "--protocol", "pupil", "--port",
                                         "0", "--seconds", "0.6"},
                                        dir / "emulator.txt");
  std::string uri;
  for (int i = 0; i < 500 && uri.empty(); ++i) {
    uri = summary_value(read_text(dir / "emulator.txt"), "uri");
    if (uri.empty()) std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(uri.rfind("pupil://127.0.0.1:", 0), 0u) << uri;
  const std::string port = uri.substr(uri.rfind(':') + 1);
  const auto list =
      run_persuade({"tracker", "list", "--gazepoint-port", "1", "--pupil-port", port, "--json"});
  ASSERT_EQ(list.exit_status, 0) << list.err;
  const json found = json::parse(list.out)["network"];
  ASSERT_EQ(found.size(), 1u) << list.out;
  EXPECT_EQ(found[0]["uri"], uri);
  EXPECT_EQ(found[0]["protocol"], "pupil");
  EXPECT_EQ(found[0]["model"], "Core (Pupil Capture 3.5.1)");
  const auto r = run_persuade(
      {"tracker", "record", uri, "--seconds", "1.2", "-o", (dir / "rec.tsv").string(), "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(wait_exit(emulator), 0);
  const json summary = json::parse(r.out);
  const std::string emulated = read_text(dir / "emulator.txt");
  EXPECT_EQ(summary_value(emulated, "records_sent"), "120");
  EXPECT_EQ(summary["records"], 120);
  EXPECT_EQ(summary["nominal_rate_hz"], 200.0);
  EXPECT_EQ(summary["sequence_missing"], 0);
  EXPECT_EQ(summary["parse_losses"], 0);
  const std::string tsv = read_text(dir / "rec.tsv");
  EXPECT_NE(tsv.find("# words\tx,y,confidence,seq"), std::string::npos) << tsv.substr(0, 300);
  std::int64_t rows = 0, expected_index = 0;
  for (std::size_t at = 0; (at = tsv.find('\n', at)) != std::string::npos; ++at) {
    const std::size_t begin = at + 1;
    if (begin >= tsv.size() || tsv[begin] == '#' || tsv.compare(begin, 5, "index") == 0) continue;
    EXPECT_EQ(std::stoll(tsv.substr(begin, tsv.find('\t', begin) - begin)), expected_index++);
    ++rows;
  }
  EXPECT_EQ(rows, 120);
  // Nothing listens on the emulator's port any more: a one-line error.
  const auto refused = run_persuade({"tracker", "record", uri, "--seconds", "1"});
  EXPECT_EQ(refused.exit_status, 1);
  EXPECT_NE(refused.err.find("connection refused"), std::string::npos) << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1);
}

TEST(TrackerCli, RecordAppliesACalibrationAndReplayReadsTheFile) {
  TempDir dir;
  const auto cal =
      run_persuade({"tracker", "calibrate", "sim:", "-o", (dir / "cal.json").string(), "--json"});
  ASSERT_EQ(cal.exit_status, 0) << cal.err;
  const auto rec = run_persuade({"tracker", "record", "sim:?rate=60", "--seconds", "0.5", "-o",
                                 (dir / "r.tsv").string(), "--calibration",
                                 (dir / "cal.json").string(), "--json"});
  ASSERT_EQ(rec.exit_status, 0) << rec.err;
  // How many records 0.5 s of the steady clock gives depends on the machine's
  // load; the replay must give back exactly those.
  const auto rows = json::parse(rec.out)["records"].get<int>();
  EXPECT_GT(rows, 0);
  EXPECT_LE(rows, 60);
  const auto replay =
      run_persuade({"tracker", "record", "replay:" + (dir / "r.tsv").string() + "?speed=max",
                    "--seconds", "5", "-o", (dir / "r2.tsv").string(), "--json"});
  ASSERT_EQ(replay.exit_status, 0) << replay.err;
  EXPECT_EQ(json::parse(replay.out)["records"], rows);
  EXPECT_NE(read_text(dir / "r.tsv").find("# calibration\t{"), std::string::npos);
}

TEST(TrackerCli, RecordWritesToTheStoreAcrossSessions) {
  TempDir dir;
  const auto db = (dir / "study.db").string();
  std::int64_t recorded = 0;  // as each run reports (real time: load decides the count)
  for (int session = 0; session < 2; ++session) {
    const auto r = run_persuade({"tracker", "record", "sim:?rate=100", "--seconds", "0.5",
                                 "--store", db, "--subject", "S07", "--json"});
    ASSERT_EQ(r.exit_status, 0) << r.err;
    const auto records = json::parse(r.out)["records"].get<std::int64_t>();
    EXPECT_GT(records, 0);
    recorded += records;
  }
  const auto e = run_persuade({"export", "csv", db, "-o", (dir / "csv").string()});
  ASSERT_EQ(e.exit_status, 0) << e.err;
  const std::string samples = read_text(dir / "csv" / "samples.csv");
  const auto rows = std::count(samples.begin(), samples.end(), '\n') - 1;
  EXPECT_EQ(rows, recorded);
  const std::string sessions = read_text(dir / "csv" / "sessions.csv");
  EXPECT_EQ(std::count(sessions.begin(), sessions.end(), '\n') - 1, 2);
}

TEST(TrackerCli, CalibrateReportsAcceptanceAndExclusion) {
  const auto good = run_persuade({"tracker", "calibrate", "sim:?noise_px=6", "--json"});
  ASSERT_EQ(good.exit_status, 0) << good.err;
  const json g = json::parse(good.out);
  EXPECT_TRUE(g["accepted"].get<bool>());
  EXPECT_EQ(g["validation"].size(), 16u);
  EXPECT_LE(g["max_accuracy_px"].get<double>(), 30.0);
  const auto bad = run_persuade({"tracker", "calibrate", "sim:", "--dense-offset-px", "60,-40",
                                 "--max-attempts", "1", "--json"});
  EXPECT_EQ(bad.exit_status, 1);
  const json b = json::parse(bad.out);
  EXPECT_TRUE(b["excluded"].get<bool>());
  EXPECT_EQ(b["exclusion_reason"].get<std::string>().rfind(
                "calibration failed 1 times; last: validation point", 0),
            0u);
}

TEST(TrackerCli, BadInputGivesOneLineAndNoFile) {
  TempDir dir;
  const auto out = (dir / "r.tsv").string();
  auto r = run_persuade({"tracker", "record", "serial:/dev/ttyUSB0", "--seconds", "1", "-o", out});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err,
            "persuade: tracker URI 'serial:/dev/ttyUSB0': unknown scheme 'serial:' (expected "
            "iscan:, gazepoint://, pupil://, sim: or replay:)\n");
  r = run_persuade(
      {"tracker", "record", "iscan:/dev/ttyUSB_persuade_missing", "--seconds", "1", "-o", out});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err.rfind("persuade: /dev/ttyUSB_persuade_missing: no such serial port", 0), 0u)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  r = run_persuade(
      {"tracker", "record", "iscan:/dev/ttyS0?baud=1234", "--seconds", "1", "-o", out});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.err.find("baud 1234 is not supported"), std::string::npos) << r.err;
  r = run_persuade({"tracker", "emulate", "--link", (dir / "x").string(), "--faults", "jitter=3"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(
      r.err,
      "persuade: --faults: unknown fault 'jitter' (expected garbage, truncate, stall, hangup or jump)\n");
  r = run_persuade({"tracker", "calibrate", "iscan:/dev/ttyS0"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(TrackerCli, SilentTrackerTimesOutWithExitOne) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  grantpt(master);
  unlockpt(master);
  const std::string slave = ptsname(master);
  TempDir dir;
  const auto r = run_persuade({"tracker", "record", "iscan:" + slave + "?timeout_ms=300",
                               "--seconds", "3", "-o", (dir / "r.tsv").string()});
  ::close(master);
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_EQ(
      r.err,
      "persuade: " + slave +
          ": no data from the tracker for 300 ms (is it switched on and in binary output mode?)\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "r.tsv"));
}

TEST(TrackerCli, PermissionDeniedIsReported) {
  // Root opens any file, so as root the command runs as nobody; the folder
  // is open to it (the output file must be creatable, only the port not).
  if (!unprivileged_can_run_persuade()) {
    GTEST_SKIP() << "running as root and " << PERSUADE_EXE << " is not reachable by others";
  }
  TempDir dir;
  std::filesystem::permissions(dir.path(),
                               std::filesystem::perms::all | std::filesystem::perms::sticky_bit);
  write_text(dir / "tty", "");
  std::filesystem::permissions(dir / "tty", std::filesystem::perms::none);
  const auto r = run_persuade_unprivileged({"tracker", "record",
                                            "iscan:" + (dir / "tty").string() + "?port=termios",
                                            "--seconds", "1", "-o", (dir / "r.tsv").string()});
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_NE(r.err.find(": permission denied"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace persuade::testing
