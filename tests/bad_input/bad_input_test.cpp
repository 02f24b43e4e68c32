// The bad-input catalogue: one case per documented error message of every
// command, read from catalogue.tsv (one row per case, see the header of
// that file). Each case runs the built `persuade` in a fresh folder holding
// the case's input files and asserts
//   - the exit status,
//   - the exact error line ("persuade: ..." - the last line of stderr other
//     than CLI11's "Run 'persuade --help'" hint),
//   - that the folder is exactly as before: no output file, no temporary
//     file left behind, inputs untouched.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdio>
#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "persuade/store/recording_store.hpp"
#include "persuade/core/text.hpp"
#include "persuade/filter/mesh_io.hpp"
#include "persuade/filter/procedural.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using persuade::testing::TempDir;

namespace {

struct Case {
  std::string name;
  std::string files;
  std::string args;
  int exit_status = 0;
  std::string message;
};

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

/// Cell escapes: \n newline, \t tab, \\ backslash.
std::string unescape(const std::string& cell) {
  std::string out;
  for (std::size_t i = 0; i < cell.size(); ++i) {
    if (cell[i] == '\\' && i + 1 < cell.size()) {
      const char c = cell[++i];
      out += c == 'n' ? '\n' : c == 't' ? '\t' : c;
    } else {
      out += cell[i];
    }
  }
  return out;
}

std::vector<std::string> split_tabs(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, '\t')) cells.push_back(cell);
  if (!line.empty() && line.back() == '\t') cells.emplace_back();
  return cells;
}

std::vector<Case> load_catalogue() {
  std::ifstream in(PERSUADE_BAD_INPUT_CATALOGUE);
  std::vector<Case> cases;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {  // case, files, args, exit, message
      header = false;
      continue;
    }
    const auto cells = split_tabs(line);
    if (cells.size() != 5) {
      ADD_FAILURE() << "catalogue.tsv: row with " << cells.size() << " cells: " << line;
      continue;
    }
    cases.push_back({cells[0], cells[1], cells[2], std::stoi(cells[3]), cells[4]});
  }
  return cases;
}

/// A small valid store: one study, subject S01, one session, 30 samples.
void make_store(const fs::path& path) {
  persuade::store::StudyInfo study;
  study.name = "catalogue";
  study.protocol_hash = std::string(64, 'a');
  study.protocol_version = "1";
  study.program_version = "test";
  auto store = persuade::store::RecordingStore::create(path, study);
  persuade::store::SubjectRecord subject;
  subject.code = "S01";
  store->add_subject(subject);
  persuade::store::SessionRecord session;
  session.subject_code = "S01";
  session.tracker_uri = "sim:";
  const std::int64_t id = store->begin_session(session);
  for (int i = 0; i < 30; ++i) {
    persuade::GazeSample s;
    s.index = i;
    s.device_time_us = i * 16'667;
    s.host_time_us = s.device_time_us;
    s.raw_x = s.x_px = 100 + i;
    s.raw_y = s.y_px = 200;
    s.flags = persuade::kSampleValid;
    store->record_sample(id, s);
  }
  store->close();
}

/// An SQLite database that is not a recording store.
void make_foreign_sqlite(const fs::path& path) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(
      sqlite3_exec(db, "CREATE TABLE t(x); INSERT INTO t VALUES (1);", nullptr, nullptr, nullptr),
      SQLITE_OK);
  sqlite3_close(db);
}

/// Files of a case: "name=content" items separated by " ;; "; content
/// "@tetra" is a valid 12-vertex mesh (format by extension), "@icosphere"
/// a valid 162-vertex sphere, "@store" a valid recording store, "@sqlite"
/// an SQLite database of another program.
void create_files(const Case& c, const fs::path& dir) {
  if (c.files.empty()) return;
  std::size_t start = 0;
  while (start <= c.files.size()) {
    std::size_t end = c.files.find(" ;; ", start);
    if (end == std::string::npos) end = c.files.size();
    const std::string item = c.files.substr(start, end - start);
    const std::size_t eq = item.find('=');
    ASSERT_NE(eq, std::string::npos) << c.name << ": file item without '=': " << item;
    const fs::path path = dir / item.substr(0, eq);
    const std::string content = item.substr(eq + 1);
    fs::create_directories(path.parent_path());
    if (content == "@tetra" || content == "@icosphere") {
      persuade::filter::Mesh mesh = persuade::filter::icosphere(content == "@tetra" ? 0 : 2);
      persuade::filter::write_mesh(path, mesh);
    } else if (content == "@store") {
      make_store(path);
    } else if (content == "@sqlite") {
      make_foreign_sqlite(path);
    } else {
      persuade::testing::write_text(path, unescape(content));
    }
    start = end + 4;
  }
}

/// Every file below `dir` with its bytes: "nothing left behind, nothing touched".
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(entry.path(), dir).string();
    files[rel] = entry.is_regular_file() ? persuade::testing::read_text(entry.path()) : "<dir>";
  }
  return files;
}

std::string error_line(const std::string& err) {
  std::string last;
  for (const auto& line : persuade::text::split(err, '\n')) {
    const std::string text(line);
    if (text.empty() || text.rfind("Run 'persuade", 0) == 0) continue;
    last = text;
  }
  return last;
}

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, FailsWithTheDocumentedMessageAndLeavesNothingBehind) {
  const Case& c = GetParam();
  TempDir dir;
  create_files(c, dir.path());
  const auto before = snapshot(dir.path());
  std::vector<std::string> args;
  for (const auto& a : persuade::text::split(c.args, ' '))
    if (!a.empty())
      args.push_back(unescape(replace_all(std::string(a), "{dir}", dir.path().string())));
  const auto result = persuade::testing::run_persuade(args, "", dir.path());
  // PERSUADE_CATALOGUE_PRINT=1 prints what each case gives, for writing new rows.
  if (std::getenv("PERSUADE_CATALOGUE_PRINT")) {
    std::printf("ACTUAL\t%s\t%d\t%s\n", c.name.c_str(), result.exit_status,
                replace_all(error_line(result.err), dir.path().string(), "{dir}").c_str());
  }
  EXPECT_EQ(result.exit_status, c.exit_status) << result.err;
  EXPECT_EQ(error_line(result.err), replace_all(c.message, "{dir}", dir.path().string()))
      << "whole stderr:\n"
      << result.err;
  EXPECT_EQ(snapshot(dir.path()), before) << "files were created, changed or removed";
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string name = info.param.name;
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInput, ::testing::ValuesIn(load_catalogue()), case_name);

}  // namespace
