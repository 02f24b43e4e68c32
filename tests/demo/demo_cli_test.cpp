// `persuade demo` end to end on a reduced study (4 subjects): every
// stage through the real presenter (headless, with no DISPLAY), the
// emulated ISCAN chain, the store, the analysis and BIDS.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "persuade/store/store_reader.hpp"
#include "browser_check.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using persuade::testing::read_text;
using persuade::testing::run_persuade;
using persuade::testing::TempDir;

namespace {

std::vector<std::vector<std::string>> read_csv(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(file));
  for (std::string line; std::getline(in, line);) {
    // RFC 4180 cells: quoted cells may hold commas ("methods, all sets").
    std::vector<std::string> cells(1);
    bool quoted = false;
    for (char c : line) {
      if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        cells.emplace_back();
      } else {
        cells.back() += c;
      }
    }
    rows.push_back(cells);
  }
  return rows;
}

// Every row's value in each named column parses as a finite number.
void expect_finite_columns(const fs::path& file, const std::vector<std::string>& columns,
                           std::size_t min_rows,
                           const std::pair<std::string, std::string>& only = {}) {
  const auto rows = read_csv(file);
  ASSERT_GT(rows.size(), min_rows) << file;
  const auto& header = rows.front();
  const auto index = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name << " in " << file;
    return static_cast<std::size_t>(it - header.begin());
  };
  std::size_t checked = 0;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    if (!only.first.empty() && rows[r][index(only.first)] != only.second) continue;
    ++checked;
    for (const auto& c : columns) {
      const std::string& cell = rows[r].at(index(c));
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      EXPECT_TRUE(end != cell.c_str() && std::isfinite(v))
          << file.filename() << " row " << r << " column " << c << " = '" << cell << "'";
    }
  }
  EXPECT_GE(checked, min_rows) << file;
}

void expect_png(const fs::path& file) {
  ASSERT_TRUE(fs::is_regular_file(file)) << file;
  const std::string bytes = read_text(file);
  ASSERT_GT(bytes.size(), 1000u) << file;
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << file;
}

// With no DISPLAY: the demo presents headless and needs no X server.
nlohmann::json run_demo(const fs::path& dir, int subjects, int seed) {
  ::unsetenv("DISPLAY");
  const auto r = run_persuade({"demo", "-o", dir.string(), "--subjects", std::to_string(subjects),
                               "--seed", std::to_string(seed), "--json"});
  EXPECT_EQ(r.exit_status, 0) << r.err;
  return r.exit_status == 0 ? nlohmann::json::parse(r.out) : nlohmann::json{};
}

// Column `name` of a CSV's header.
std::size_t column(const std::vector<std::vector<std::string>>& rows, const std::string& name) {
  const auto it = std::find(rows.front().begin(), rows.front().end(), name);
  EXPECT_NE(it, rows.front().end()) << name;
  return static_cast<std::size_t>(it - rows.front().begin());
}

// The data-quality section, and the accuracy rule in degrees: with the
// limit between the two worst subjects' last validations, exactly the worst
// subject is excluded, with the reason, from every trial.
void expect_data_quality_rule(const fs::path& dir) {
  const auto quality = read_csv(dir / "report" / "data_quality.csv");
  ASSERT_GT(quality.size(), 4u);
  const std::size_t subject = column(quality, "subject"), accuracy = column(quality, "mean_accuracy_deg");
  std::map<std::string, double> last;
  for (std::size_t r = 1; r < quality.size(); ++r)
    last[quality[r][subject]] = std::stod(quality[r][accuracy]);
  ASSERT_EQ(last.size(), 4u);
  std::vector<std::pair<double, std::string>> sorted;
  for (const auto& [s, a] : last) sorted.push_back({a, s});
  std::sort(sorted.begin(), sorted.end());
  const double limit = (sorted[2].first + sorted[3].first) / 2;
  const std::string worst = sorted[3].second;
  expect_png(dir / "report" / "data_quality.png");
  EXPECT_NE(read_text(dir / "report" / "index.html").find("<h2>Data quality</h2>"),
            std::string::npos);

  char limit_text[32];
  std::snprintf(limit_text, sizeof limit_text, "%.6f", limit);
  const auto r = run_persuade({"analyze", (dir / "study.sqlite").string(), "-o",
                               (dir / "strict").string(), "--max-accuracy-deg", limit_text,
                               "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto metrics = read_csv(dir / "strict" / "trial_metrics.csv");
  const std::size_t who = column(metrics, "subject"), excluded = column(metrics, "excluded"),
                    reason = column(metrics, "exclusion_reason");
  char expected_reason[96];
  std::snprintf(expected_reason, sizeof expected_reason, "validation accuracy %.2f° > %.2f°",
                sorted[3].first, limit);
  int excluded_trials = 0;
  for (std::size_t i = 1; i < metrics.size(); ++i) {
    const bool is_worst = metrics[i][who] == worst;
    if (is_worst) {
      EXPECT_EQ(metrics[i][excluded], "1");
      EXPECT_EQ(metrics[i][reason], expected_reason);
    }
    if (metrics[i][excluded] == "1") ++excluded_trials;
  }
  EXPECT_EQ(nlohmann::json::parse(r.out)["excluded_trials"].get<int>(), excluded_trials);
  EXPECT_GE(excluded_trials, 9);
}

// The demo's front page and its analysis report in headless chromium: the
// sections the researcher looks for are there, and every image loads,
// every link resolves, nothing is printed to the console, and the page is
// not blank.
void expect_pages_work_in_browser(const fs::path& dir) {
  if (persuade::testing::chromium_executable().empty()) {
    std::cerr << "chromium is not installed: the browser check is left out\n";
    return;
  }
  const std::vector<std::pair<fs::path, std::vector<std::string>>> pages{
      {dir / "index.html", {"Fig. 6", "Table 1", "Table 2", "Table 3", "Fig. 8"}},
      {dir / "report" / "index.html",
       {"Fig. 6", "Figs. 8 and 3", "Table 1", "Main sequence", "Scanpaths", "Data quality",
        "Linear mixed model", "Interest-area measures"}}};
  for (const auto& [page, headings] : pages) {
    const auto check = persuade::testing::check_page_in_browser(page, dir / "browser-check");
    ASSERT_TRUE(check.finished) << page << "\n" << check.log;
    for (const std::string& h : headings) {
      const bool found = std::any_of(check.headings.begin(), check.headings.end(),
                                     [&](const std::string& x) { return x.rfind(h, 0) == 0; });
      EXPECT_TRUE(found) << page << ": no heading " << h;
    }
    EXPECT_TRUE(check.images_broken.empty()) << page << ": " << check.images_broken.front();
    EXPECT_GE(check.images_ok.size(), 10u) << page;
    EXPECT_TRUE(check.links_broken.empty()) << page << ": " << check.links_broken.front();
    EXPECT_TRUE(check.console.empty()) << page << ": " << check.console.front();
    EXPECT_GT(check.screenshot_grey_sd, 5.0) << page;
    if (page == dir / "index.html") {
      const auto& ok = check.images_ok;
      EXPECT_NE(std::find(ok.begin(), ok.end(), "report/fig6_roi_fixation.png"), ok.end())
          << "Fig. 6 bars on the front page";
    }
  }
}

// The BIDS export through the BIDS validator (npm bids-validator 1.x). It
// predates the eye-tracking extension, so it calls the physioevents files
// NOT_INCLUDED, and with one author it asks whether Authors lists everyone
// (TOO_FEW_AUTHORS); docs/store.md lists both. Nothing else may remain.
void expect_bids_validates(const fs::path& bids) {
  const fs::path validator = PERSUADE_BIDS_VALIDATOR;
  if (!fs::exists(validator)) {
    std::cerr << "bids-validator is not installed (scripts/test-tools.sh): check left out\n";
    return;
  }
  const auto r = persuade::testing::run_program({validator.string(), bids.string(), "--json"});
  const auto report = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(report.is_discarded()) << r.out << r.err;
  for (const auto& issue : report["issues"]["errors"]) {
    const std::string key = issue["key"];
    if (key != "NOT_INCLUDED") {
      ADD_FAILURE() << "BIDS validator error " << key << ": " << issue.value("reason", "");
      continue;
    }
    for (const auto& f : issue["files"]) {
      const std::string name = f["file"]["relativePath"];
      EXPECT_NE(name.find("_physioevents."), std::string::npos) << "NOT_INCLUDED " << name;
    }
  }
  for (const auto& issue : report["issues"]["warnings"]) {
    const std::string key = issue["key"];
    EXPECT_EQ(key, "TOO_FEW_AUTHORS") << "BIDS validator warning " << key << ": "
                                      << issue.value("reason", "");
  }
}

}  // namespace

TEST(DemoCli, FourSubjectStudyRunsEveryStageAndASecondRunReusesIt) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "demo";
  // Seed 1: the demo is deterministic per seed, and with only 4 subjects and
  // the observers' low ROI share on the creatures (about 1-2 %) some seeds
  // (e.g. 2, 3, 5) give a cell where all four subjects have 0 %, for which t
  // and F are undefined and reported NA. This test checks the pipeline, not
  // the model, so it uses a seed whose every cell has variance.
  const auto j = run_demo(dir, 4, 1);
  ASSERT_FALSE(j.is_null());
  EXPECT_EQ(j["included_subjects"], 4);
  EXPECT_EQ(j["records_lost"], 0);
  EXPECT_EQ(j["sessions_run"].get<int>(), 4 + j["excluded_subjects"].get<int>());

  // Tables 1-3 with finite values.
  expect_finite_columns(dir / "report" / "table1.csv", {"F", "p", "df", "df_error"}, 5,
                        {"design", "between"});
  expect_finite_columns(dir / "report" / "table2.csv", {"t", "df", "p", "mean_diff"}, 9);
  expect_finite_columns(dir / "report" / "table3.csv", {"mean_dwell_s"}, 9);
  const std::string index = read_text(dir / "index.html");
  for (const char* heading : {"Table 1", "Table 2", "Table 3", "Fig. 6", "Fig. 4", "Fig. 8",
                              "Fig. 3", "Confound check", "Subjects and exclusions",
                              "Parameters"}) {
    EXPECT_NE(index.find(heading), std::string::npos) << heading;
  }
  // Figures: Fig. 6 bars, a Fig. 7 heat map per stimulus seen, Figs. 4, 8, 3.
  expect_png(dir / "report" / "fig6_roi_fixation.png");
  int heatmaps = 0;
  for (const auto& e : fs::directory_iterator(dir / "report" / "heatmaps")) {
    expect_png(e.path());
    ++heatmaps;
  }
  EXPECT_GE(heatmaps, 9);
  std::map<std::string, int> figures;
  for (const auto& e : fs::directory_iterator(dir / "figures")) {
    if (e.path().extension() != ".png") continue;
    expect_png(e.path());
    ++figures[e.path().filename().string().substr(0, 4)];
  }
  EXPECT_EQ(figures["fig4"], 6);  // per set and region
  EXPECT_EQ(figures["fig8"], 3);  // per set
  EXPECT_EQ(figures["fig3"], 3);
  // The analysis report shows the stimuli too (Figs. 8 and 3), and so does
  // a later `persuade analyze` of the store alone: the store keeps the
  // protocol's text, the stimuli sit beside it.
  const std::string report_index = read_text(dir / "report" / "index.html");
  EXPECT_NE(report_index.find("Figs. 8 and 3"), std::string::npos);
  for (const char* set : {"golfball", "relief", "armadillos"})
    expect_png(dir / "report" / "figures" / (std::string("fig8-") + set + ".png"));
  EXPECT_EQ(persuade::store::StoreReader(dir / "study.sqlite").study().protocol_text,
            read_text(dir / "kim-varshney-2008.toml"));
  const auto analyzed = run_persuade({"analyze", (dir / "study.sqlite").string(), "-o",
                                      (dir / "again").string()});
  ASSERT_EQ(analyzed.exit_status, 0) << analyzed.err;
  expect_png(dir / "again" / "figures" / "fig8-relief.png");
  expect_png(dir / "again" / "figures" / "fig3-armadillos.png");
  expect_data_quality_rule(dir);
  expect_pages_work_in_browser(dir);
  // Confound check: one row per study image and region mask (15 x 2).
  EXPECT_EQ(read_csv(dir / "confounds.csv").size(), 31u);
  EXPECT_TRUE(fs::is_regular_file(dir / "bids" / "dataset_description.json"));
  EXPECT_TRUE(fs::is_regular_file(dir / "bids" / "stimuli" / "golfball-original.png"));
  expect_bids_validates(dir / "bids");

  // Second run: stimuli, sessions and Fig. 4 reused; same tables.
  const std::string table2 = read_text(dir / "report" / "table2.csv");
  const auto again = run_demo(dir, 4, 1);
  ASSERT_FALSE(again.is_null());
  EXPECT_EQ(again["sessions_run"], 0);
  EXPECT_EQ(read_text(dir / "report" / "table2.csv"), table2);
}

TEST(DemoCli, SameSeedGivesIdenticalStoreSamples) {
  TempDir tmp;
  ASSERT_FALSE(run_demo(tmp.path() / "a", 4, 9).is_null());
  ASSERT_FALSE(run_demo(tmp.path() / "b", 4, 9).is_null());
  const persuade::store::StoreReader a(tmp.path() / "a" / "study.sqlite");
  const persuade::store::StoreReader b(tmp.path() / "b" / "study.sqlite");
  const auto sa = a.sessions(), sb = b.sessions();
  ASSERT_EQ(sa.size(), sb.size());
  ASSERT_GE(sa.size(), 4u);
  for (std::size_t i = 0; i < sa.size(); ++i) {
    const auto x = a.raw_samples(sa[i].id), y = b.raw_samples(sb[i].id);
    ASSERT_EQ(x.size(), y.size()) << "session " << i;
    ASSERT_GT(x.size(), 3000u);
    for (std::size_t k = 0; k < x.size(); ++k) {
      ASSERT_EQ(x[k].device_time_us, y[k].device_time_us) << k;
      ASSERT_EQ(x[k].raw_x, y[k].raw_x) << k;
      ASSERT_EQ(x[k].raw_y, y[k].raw_y) << k;
      // Calibrated position: NaN before the calibration exists, in both.
      ASSERT_TRUE(x[k].x_px == y[k].x_px || (std::isnan(x[k].x_px) && std::isnan(y[k].x_px))) << k;
    }
  }
  // Trials and their onsets agree too.
  const auto ta = a.complete_trials(), tb = b.complete_trials();
  ASSERT_EQ(ta.size(), tb.size());
  for (std::size_t i = 0; i < ta.size(); ++i) {
    EXPECT_EQ(ta[i].image, tb[i].image);
    EXPECT_EQ(ta[i].onset_device_us, tb[i].onset_device_us);
  }
}
