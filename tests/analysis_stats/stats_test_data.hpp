#pragma once
// Reference data of the statistics tests (tests/data/stats/).
#include <string>

#include "persuade/analysis/table.hpp"
#include "test_support.hpp"

namespace persuade::testing {

/// Reads tests/data/stats/<relative> as a DataTable.
inline analysis::DataTable load_stats_table(const std::string& relative) {
  return analysis::DataTable::read_file(test_data_dir() / "stats" / relative);
}

}  // namespace persuade::testing
