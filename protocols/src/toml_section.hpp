#pragma once
// Reading a TOML table with strict validation: every key read is recorded,
// and finish() rejects the keys nobody asked for (with the nearest valid key
// suggested). Errors name file, line and the key's full path.
#include <toml++/toml.h>

#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "persuade/core/error.hpp"

namespace persuade::protocols::detail {

class Section {
 public:
  Section(const toml::table& table, std::string path, std::string file)
      : table_(table), path_(std::move(path)), file_(std::move(file)) {}

  bool has(std::string_view key) const { return table_.contains(key); }
  std::string string(std::string_view key, std::string fallback);
  std::string required_string(std::string_view key);
  double number(std::string_view key, double fallback, double min, double max);
  std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t min,
                       std::int64_t max);
  std::vector<std::string> strings(std::string_view key, std::vector<std::string> fallback);
  std::vector<double> numbers(std::string_view key, std::size_t count,
                              std::vector<double> fallback);
  /// A nested table; nullopt when absent. The child checks its own keys.
  std::optional<Section> table(std::string_view key);
  /// An array of tables ([[key]]); empty when absent.
  std::vector<Section> tables(std::string_view key);
  /// Rejects every key not read so far. `allowed` adds keys read elsewhere.
  void finish(const std::vector<std::string>& allowed = {});

  [[noreturn]] void fail(std::string_view key, const std::string& what) const;
  [[noreturn]] void fail_here(const std::string& what) const;
  std::string key_path(std::string_view key) const;
  const std::string& file() const { return file_; }

 private:
  const toml::node* node(std::string_view key);
  SourceLocation location_of(const toml::node* node) const;

  const toml::table& table_;
  std::string path_;
  std::string file_;
  std::set<std::string, std::less<>> read_;
};

}  // namespace persuade::protocols::detail
