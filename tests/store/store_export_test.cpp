// BIDS and CSV exports of a populated store, through the library and the CLI.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <zlib.h>
#include <csignal>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "persuade/core/error.hpp"
#include "persuade/store/export.hpp"
#include "persuade/store/store_reader.hpp"
#include "persuade/core/text.hpp"
#include "store_fixture.hpp"
#include "test_support.hpp"

namespace persuade::store {
namespace {
namespace fs = std::filesystem;
using persuade::testing::read_text;
using persuade::testing::run_persuade;
using persuade::testing::TempDir;
using persuade::testing::write_text;
using namespace persuade::store::testing;

std::string gunzip(const fs::path& path) {
  gzFile f = gzopen(path.c_str(), "rb");
  EXPECT_NE(f, nullptr) << path;
  std::string out;
  char buffer[65536];
  int n = 0;
  while ((n = gzread(f, buffer, sizeof buffer)) > 0)
    out.append(buffer, static_cast<std::size_t>(n));
  gzclose(f);
  return out;
}

std::vector<std::vector<std::string>> rows_of(const std::string& text, char sep) {
  std::vector<std::vector<std::string>> rows;
  for (auto line : persuade::text::split(text, '\n')) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    for (auto cell : persuade::text::split(line, sep)) cells.emplace_back(cell);
    rows.push_back(std::move(cells));
  }
  return rows;
}

nlohmann::json json_of(const fs::path& path) {
  return nlohmann::json::parse(read_text(path));
}

class StoreExport : public ::testing::Test {
 protected:
  void SetUp() override { written = make_populated_store(store); }
  TempDir dir;
  fs::path store = dir / "study.persuade";
  PopulatedStore written;
};

TEST_F(StoreExport, BidsHasDatasetFilesAndOneRunPerCompleteTrial) {
  const fs::path out = dir / "bids";
  const ExportSummary summary = export_bids(store, out);
  EXPECT_EQ(summary.subjects, 1);  // S02 is excluded
  EXPECT_EQ(summary.trials, 3);
  EXPECT_EQ(summary.samples, 3 * 60);
  const auto description = json_of(out / "dataset_description.json");
  EXPECT_EQ(description["BIDSVersion"], "1.11.0");
  EXPECT_EQ(description["DatasetType"], "raw");
  EXPECT_EQ(description["Name"], "kim-varshney-2008");
  EXPECT_EQ(description["GeneratedBy"][0]["Name"], "persuade");
  const auto participants = rows_of(read_text(out / "participants.tsv"), '\t');
  ASSERT_EQ(participants.size(), 2u);
  EXPECT_EQ(participants[0][0], "participant_id");
  EXPECT_EQ(participants[1][0], "sub-S01");
  EXPECT_EQ(participants[1][2], "included");
  const fs::path beh = out / "sub-S01" / "ses-1" / "beh";
  for (int run = 1; run <= 3; ++run) {
    const std::string stem = "sub-S01_ses-1_task-freeviewing_run-" + std::to_string(run);
    for (const char* suffix : {"_recording-eye1_physio.tsv.gz", "_recording-eye1_physio.json",
                               "_recording-eye1_physioevents.tsv.gz",
                               "_recording-eye1_physioevents.json", "_events.tsv"}) {
      EXPECT_TRUE(fs::exists(beh / (stem + suffix))) << stem + suffix;
    }
  }
  EXPECT_FALSE(fs::exists(out / "sub-S02"));
  EXPECT_FALSE(fs::exists(dir / ("bids.tmp-" + std::to_string(::getpid()))));
}

TEST_F(StoreExport, BidsPhysioSidecarCarriesTheRequiredEyeTrackingFields) {
  const fs::path out = dir / "bids";
  export_bids(store, out);
  const auto j = json_of(
      out / "sub-S01/ses-1/beh/sub-S01_ses-1_task-freeviewing_run-2_recording-eye1_physio.json");
  EXPECT_EQ(j["PhysioType"], "eyetrack");
  EXPECT_EQ(j["SamplingFrequency"], 60.0);
  // First sample of the re-run attempt (onset 6 s) is i = 360 at 6 000 120 us.
  EXPECT_DOUBLE_EQ(j["StartTime"].get<double>(), (360 * 16667 - 6'000'000) / 1e6);
  EXPECT_EQ(j["Columns"],
            nlohmann::json({"timestamp", "x_coordinate", "y_coordinate", "pupil_size"}));
  EXPECT_EQ(j["RecordedEye"], "right");
  EXPECT_EQ(j["SampleCoordinateSystem"], "gaze-on-screen");
  EXPECT_EQ(j["CalibrationCount"], 1);
  EXPECT_EQ(j["CalibrationType"], "HV13");
  EXPECT_EQ(j["CalibrationPosition"].size(), 13u);
  EXPECT_EQ(j["CalibrationPosition"][1], nlohmann::json({190.0, 80.0}));
  EXPECT_EQ(j["CalibrationUnit"], "deg");
  // Last attempt per point: 16 points, accuracy 0.25 + 0.01 i.
  EXPECT_NEAR(j["AverageCalibrationError"].get<double>(), 0.325, 1e-12);
  EXPECT_NEAR(j["MaximalCalibrationError"].get<double>(), 0.40, 1e-12);
  EXPECT_NEAR(j["ScreenDistance"].get<double>(), 0.6096, 1e-12);
  EXPECT_EQ(j["ScreenOrigin"], nlohmann::json({"top", "left"}));
  EXPECT_EQ(j["ScreenResolution"], nlohmann::json({1280, 1024}));
  EXPECT_NEAR(j["ScreenSize"][0].get<double>(), 0.3379, 1e-12);
  EXPECT_NEAR(j["ScreenSize"][1].get<double>(), 0.2703, 1e-12);
  EXPECT_EQ(j["timestamp"]["Units"], "us");
}

// A Pupil Core session's physio files carry the gaze confidence as a fifth
// column, declared in the sidecar; other trackers' files have four.
TEST(StoreExportPupil, BidsPhysioOfAPupilSessionCarriesConfidence) {
  TempDir dir;
  const fs::path store = dir / "pupil.persuade";
  make_populated_store(store, "pupil://127.0.0.1:50020");
  const fs::path out = dir / "bids";
  export_bids(store, out);
  const fs::path stem = out / "sub-S01/ses-1/beh/sub-S01_ses-1_task-freeviewing_run-2_recording-eye1";
  const auto j = json_of(fs::path(stem.string() + "_physio.json"));
  EXPECT_EQ(j["Columns"], nlohmann::json({"timestamp", "x_coordinate", "y_coordinate",
                                          "pupil_size", "confidence"}));
  EXPECT_TRUE(j["confidence"].contains("Description"));
  EXPECT_EQ(j["Manufacturer"], "Pupil Labs");
  const auto rows = rows_of(gunzip(fs::path(stem.string() + "_physio.tsv.gz")), '\t');
  ASSERT_EQ(rows.size(), 60u);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const GazeSample s = make_sample(360 + static_cast<std::int64_t>(k));
    ASSERT_EQ(rows[k].size(), 5u);
    if (std::isnan(s.confidence)) {
      EXPECT_EQ(rows[k][4], "n/a");
    } else {
      EXPECT_EQ(std::stod(rows[k][4]), s.confidence);
    }
  }
}

TEST_F(StoreExport, BidsPhysioTsvIsHeaderlessGzipWithTheTrialSamples) {
  const fs::path out = dir / "bids";
  export_bids(store, out);
  const fs::path beh = out / "sub-S01/ses-1/beh";
  const auto rows = rows_of(
      gunzip(beh / "sub-S01_ses-1_task-freeviewing_run-2_recording-eye1_physio.tsv.gz"), '\t');
  ASSERT_EQ(rows.size(), 60u);  // 6 s <= t < 7 s at 60 Hz: i = 360..419
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const GazeSample s = make_sample(360 + static_cast<std::int64_t>(k));
    ASSERT_EQ(rows[k].size(), 4u);
    EXPECT_EQ(rows[k][0], std::to_string(s.device_time_us));
    if (s.valid()) {
      EXPECT_EQ(std::stod(rows[k][1]), s.x_px);  // shortest round-trip text
      EXPECT_EQ(std::stod(rows[k][2]), s.y_px);
      EXPECT_EQ(std::stod(rows[k][3]), s.pupil);
    } else {
      EXPECT_EQ(rows[k][1], "n/a");
      EXPECT_EQ(rows[k][3], "n/a");
    }
  }
  const auto events = rows_of(
      gunzip(beh / "sub-S01_ses-1_task-freeviewing_run-2_recording-eye1_physioevents.tsv.gz"),
      '\t');
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0], (std::vector<std::string>{"6000000", "n/a", "n/a", "n/a",
                                                 "stimulus_onset golfball-2 again"}));
  const auto ev_json =
      json_of(beh / "sub-S01_ses-1_task-freeviewing_run-2_recording-eye1_physioevents.json");
  EXPECT_EQ(ev_json["Columns"],
            nlohmann::json({"onset", "duration", "trial_type", "blink", "message"}));
  EXPECT_EQ(ev_json["ForeignIndexColumn"], "timestamp");
  const auto task_events =
      rows_of(read_text(beh / "sub-S01_ses-1_task-freeviewing_run-2_events.tsv"), '\t');
  ASSERT_EQ(task_events.size(), 2u);
  EXPECT_EQ(task_events[1][1], "1");  // duration 1 s
  EXPECT_EQ(task_events[1][2], "original");
  EXPECT_EQ(task_events[1][9], "2");  // attempt
  const auto stim = json_of(out / "task-freeviewing_events.json");
  EXPECT_EQ(stim["StimulusPresentation"]["ScreenResolution"], nlohmann::json({1280, 1024}));
}

TEST_F(StoreExport, CsvIsLongFormatWithEveryAttemptAndSampleTrialLinks) {
  const fs::path out = dir / "csv";
  const ExportSummary summary = export_csv(store, out);
  EXPECT_EQ(summary.samples, 1200);
  EXPECT_EQ(summary.trials, 4);
  const auto trials = rows_of(read_text(out / "trials.csv"), ',');
  ASSERT_EQ(trials.size(), 5u);
  EXPECT_EQ(trials[0][0], "trial_id");
  EXPECT_EQ(trials[0][6], "analysed");
  EXPECT_EQ(trials[2][5], "incomplete");  // position 2, attempt 1
  EXPECT_EQ(trials[2][6], "0");
  EXPECT_EQ(trials[2][21], "NA");  // no offset
  EXPECT_EQ(trials[3][6], "1");
  const auto samples = rows_of(read_text(out / "samples.csv"), ',');
  ASSERT_EQ(samples.size(), 1201u);
  // S01 sample 365 (6.08 s) belongs to the re-run attempt, sample 240 (4 s) to the
  // interrupted one (open-ended), sample 30 (0.5 s) to no trial.
  EXPECT_EQ(samples[1 + 365][2], std::to_string(written.trial_rerun_second));
  EXPECT_EQ(samples[1 + 240][2], std::to_string(written.trial_rerun_first));
  EXPECT_EQ(samples[1 + 30][2], "NA");
  EXPECT_EQ(samples[1 + 3][9], "NA");  // track loss: x_px missing
  EXPECT_EQ(samples[0][14], "confidence");
  EXPECT_EQ(std::stod(samples[1 + 2][14]), make_sample(2).confidence);
  EXPECT_EQ(samples[1 + 4][14], "NA");  // a sample without a confidence
  const std::string messages = read_text(out / "messages.csv");
  EXPECT_NE(messages.find("\"session end, \"\"ok\"\"\""), std::string::npos) << messages;
  EXPECT_EQ(rows_of(read_text(out / "validation.csv"), ',').size(), 1u + 17 + 17);
  EXPECT_EQ(rows_of(read_text(out / "calibration.csv"), ',').size(), 1u + 13 + 13);
  EXPECT_EQ(rows_of(read_text(out / "subjects.csv"), ',')[2][2], "validation failed 3 times");
}

TEST_F(StoreExport, ExistingNonEmptyOutputIsRefused) {
  const fs::path out = dir / "taken";
  write_text(out / "keep.txt", "mine");
  try {
    export_csv(store, out);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              out.string() + ": output directory already exists and is not empty");
  }
  EXPECT_EQ(read_text(out / "keep.txt"), "mine");
}

TEST_F(StoreExport, CliExportBidsPrintsOneJsonObject) {
  const fs::path out = dir / "bids";
  const auto r = run_persuade({"export", "bids", store.string(), "-o", out.string(), "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "bids");
  EXPECT_EQ(j["trials"], 3);
  EXPECT_EQ(j["samples"], 180);
  EXPECT_TRUE(fs::exists(out / "dataset_description.json"));
}

TEST_F(StoreExport, CliExportCsvSummarises) {
  const fs::path out = dir / "csv";
  const auto r = run_persuade({"export", "csv", store.string(), "-o", out.string()});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.out, "exported 2 subjects, 4 trials, 1200 samples, 4 messages to " + out.string() +
                       " (csv, 7 files)\n");
}

TEST_F(StoreExport, CliCorruptStoreExitsTwoAndLeavesNoOutput) {
  const fs::path bad = dir / "bad.persuade";
  write_text(bad, "this is not a store at all, just some text\n");
  const fs::path out = dir / "out";
  for (const char* format : {"bids", "csv"}) {
    const auto r = run_persuade({"export", format, bad.string(), "-o", out.string()});
    EXPECT_EQ(r.exit_status, 2);
    EXPECT_EQ(r.err, "persuade: " + bad.string() +
                         ": not a recording store (file is not an SQLite database)\n");
    EXPECT_EQ(r.out, "");
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(StoreExport, CliMissingStoreExitsTwo) {
  const fs::path missing = dir / "missing.persuade";
  const auto r = run_persuade({"export", "csv", missing.string(), "-o", (dir / "out").string()});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err, "persuade: " + missing.string() +
                       ": cannot open recording store (No such file or directory)\n");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(StoreExport, CliBadTaskLabelExitsTwoAndLeavesNoOutput) {
  const fs::path out = dir / "bids";
  const auto r = run_persuade(
      {"export", "bids", store.string(), "-o", out.string(), "--task", "free-viewing"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err, "persuade: task label 'free-viewing' must be letters and digits only\n");
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(StoreExport, CliOutputIsRequired) {
  const auto r = run_persuade({"export", "csv", store.string()});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.err.find("--output is required"), std::string::npos) << r.err;
}

// A file-size limit (inherited by the child, with SIGXFSZ ignored so the
// write returns EFBIG) stands in for a disk that fills up mid-export.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    ::getrlimit(RLIMIT_FSIZE, &saved_);
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limit = saved_;
    limit.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit saved_{};
  void (*old_handler_)(int) = nullptr;
};

TEST_F(StoreExport, DiskFullMidExportLeavesNoPartialDirectory) {
  for (const char* format : {"csv", "bids"}) {
    const fs::path out = dir / (std::string("out-") + format);
    persuade::testing::CommandResult r;
    {
      const FileSizeLimit limit(format == std::string("csv") ? 20000 : 600);
      r = run_persuade({"export", format, store.string(), "-o", out.string()});
    }
    EXPECT_EQ(r.exit_status, 1) << format << ": " << r.err;
    EXPECT_NE(r.err.find(": cannot write export file (disk full?)\n"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << format;
    std::vector<std::string> left;
    for (const auto& e : fs::directory_iterator(dir.path())) left.push_back(e.path().filename());
    EXPECT_EQ(left, std::vector<std::string>{"study.persuade"}) << format;
  }
}

}  // namespace
}  // namespace persuade::store

namespace persuade::store {
namespace {

using persuade::testing::run_persuade;
using persuade::testing::TempDir;
using persuade::testing::write_text;
using namespace persuade::store::testing;

TEST(StoreInfo, CountsWhatTheStoreHolds) {
  TempDir dir;
  const auto path = dir / "study.persuade";
  make_populated_store(path);
  const StoreCounts c = StoreReader(path).counts();
  EXPECT_EQ(c.subjects, 2);
  EXPECT_EQ(c.included_subjects, 1);
  EXPECT_EQ(c.sessions, 2);
  EXPECT_EQ(c.trial_attempts, 4);
  EXPECT_EQ(c.complete_trials, 3);
  EXPECT_EQ(c.samples, 1200);
  EXPECT_EQ(c.messages, 4);
  EXPECT_EQ(c.calibrations, 2);
  EXPECT_EQ(c.validations, 2);
  EXPECT_TRUE(looks_like_recording_store(path));
  write_text(dir / "trials.csv", "subject,image_set\n");
  EXPECT_FALSE(looks_like_recording_store(dir / "trials.csv"));
  EXPECT_FALSE(looks_like_recording_store(dir / "missing"));
}

TEST(StoreInfo, CliPrintsJsonAfterAFullCheck) {
  TempDir dir;
  const auto path = dir / "study.persuade";
  make_populated_store(path);
  const auto r = run_persuade({"store", "info", path.string(), "--check", "full", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["integrity"], "ok");
  EXPECT_EQ(j["protocol_version"], "1.0");
  EXPECT_EQ(j["seeds"]["validation"], 18446744073709551615u);
  EXPECT_EQ(j["samples"], 1200);
  EXPECT_EQ(j["complete_trials"], 3);
}

TEST(StoreInfo, CliCorruptStoreIsOneLineExitTwo) {
  TempDir dir;
  const auto path = dir / "study.persuade";
  make_populated_store(path);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 3);
  const auto r = run_persuade({"store", "info", path.string()});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err.rfind("persuade: " + path.string() + ": corrupt recording store (", 0), 0u)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.out, "");
}

}  // namespace
}  // namespace persuade::store
