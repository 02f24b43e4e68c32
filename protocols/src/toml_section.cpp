#include "toml_section.hpp"

#include <cmath>

#include "persuade/core/text.hpp"

namespace persuade::protocols::detail {

std::string Section::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

SourceLocation Section::location_of(const toml::node* n) const {
  SourceLocation loc{file_, {}, {}};
  const auto& region = n ? n->source() : table_.source();
  if (region.begin.line > 0) loc.line = region.begin.line;
  return loc;
}

void Section::fail(std::string_view key, const std::string& what) const {
  throw InputError(location_of(table_.get(key)), "key '" + key_path(key) + "': " + what);
}

void Section::fail_here(const std::string& what) const {
  throw InputError(
      location_of(nullptr),
      (path_.empty() ? std::string("top level") : "table '" + path_ + "'") + ": " + what);
}

const toml::node* Section::node(std::string_view key) {
  read_.insert(std::string(key));
  return table_.get(key);
}

std::string Section::string(std::string_view key, std::string fallback) {
  const toml::node* n = node(key);
  if (!n) return fallback;
  if (!n->is_string()) fail(key, "expected a string");
  return std::string(*n->value<std::string_view>());
}

std::string Section::required_string(std::string_view key) {
  if (!has(key)) fail_here("missing key '" + key_path(key) + "'");
  std::string s = string(key, "");
  if (s.empty()) fail(key, "must not be empty");
  return s;
}

double Section::number(std::string_view key, double fallback, double min, double max) {
  const toml::node* n = node(key);
  if (!n) return fallback;
  if (!n->is_number()) fail(key, "expected a number");
  const double v = *n->value<double>();
  if (!std::isfinite(v) || v < min || v > max) {
    fail(key, "must be between " + std::to_string(min) + " and " + std::to_string(max) + ", got " +
                  std::to_string(v));
  }
  return v;
}

std::int64_t Section::integer(std::string_view key, std::int64_t fallback, std::int64_t min,
                              std::int64_t max) {
  const toml::node* n = node(key);
  if (!n) return fallback;
  if (!n->is_integer()) fail(key, "expected an integer");
  const std::int64_t v = *n->value<std::int64_t>();
  if (v < min || v > max) {
    fail(key, "must be between " + std::to_string(min) + " and " + std::to_string(max) + ", got " +
                  std::to_string(v));
  }
  return v;
}

std::vector<std::string> Section::strings(std::string_view key, std::vector<std::string> fallback) {
  const toml::node* n = node(key);
  if (!n) return fallback;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of strings");
  std::vector<std::string> out;
  for (const auto& item : *a) {
    if (!item.is_string()) fail(key, "expected an array of strings");
    out.emplace_back(*item.value<std::string_view>());
  }
  return out;
}

std::vector<double> Section::numbers(std::string_view key, std::size_t count,
                                     std::vector<double> fallback) {
  const toml::node* n = node(key);
  if (!n) return fallback;
  const toml::array* a = n->as_array();
  if (!a || a->size() != count)
    fail(key, "expected an array of " + std::to_string(count) + " numbers");
  std::vector<double> out;
  for (const auto& item : *a) {
    if (!item.is_number()) fail(key, "expected an array of " + std::to_string(count) + " numbers");
    out.push_back(*item.value<double>());
  }
  return out;
}

std::optional<Section> Section::table(std::string_view key) {
  const toml::node* n = node(key);
  if (!n) return std::nullopt;
  const toml::table* t = n->as_table();
  if (!t) fail(key, "expected a table");
  return Section(*t, key_path(key), file_);
}

std::vector<Section> Section::tables(std::string_view key) {
  const toml::node* n = node(key);
  std::vector<Section> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of tables ([[" + key_path(key) + "]])");
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::table* t = (*a)[i].as_table();
    if (!t) fail(key, "expected an array of tables ([[" + key_path(key) + "]])");
    out.emplace_back(*t, key_path(key) + "[" + std::to_string(i + 1) + "]", file_);
  }
  return out;
}

void Section::finish(const std::vector<std::string>& allowed) {
  for (const auto& [key, value] : table_) {
    const std::string k(key.str());
    if (read_.count(k)) continue;
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k;
    if (ok) continue;
    std::vector<std::string> candidates(read_.begin(), read_.end());
    candidates.insert(candidates.end(), allowed.begin(), allowed.end());
    std::string message = "unknown key";
    const std::string hint = text::nearest(k, candidates);
    if (!hint.empty()) message += " (did you mean '" + hint + "'?)";
    SourceLocation loc{file_, {}, {}};
    if (key.source().begin.line > 0)
      loc.line = key.source().begin.line;
    else if (value.source().begin.line > 0)
      loc.line = value.source().begin.line;
    throw InputError(loc, "key '" + key_path(k) + "': " + message);
  }
}

}  // namespace persuade::protocols::detail
