#pragma once
// Helpers shared by the filter_core tests.
#include <filesystem>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace persuade::filter::testing {

/// ../shared/data/meshes/<name>.
inline std::filesystem::path shared_mesh(const std::string& name) {
  return ::persuade::testing::shared_data_dir() / "meshes" / name;
}

/// The shared meshes that exist on this machine (empty in a user's clone).
inline std::vector<std::filesystem::path> shared_meshes() {
  std::vector<std::filesystem::path> found;
  for (const char* name : {"armadillo.off", "fandisk.obj", "igea.ply", "nefertiti.obj", "spot.obj",
                           "stanford-bunny.obj"}) {
    if (std::filesystem::exists(shared_mesh(name))) found.push_back(shared_mesh(name));
  }
  return found;
}

}  // namespace persuade::filter::testing
