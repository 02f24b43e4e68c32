#pragma once
// REGION.toml, the region file `persuade select` writes (docs/select.md):
//
//   # Region of interest from `persuade select` (docs/select.md)
//   mesh = "bunny.ply"                       # informative
//   camera = "eye=..;target=..;up=..;fov=..;size=WxH"
//   roi = "vertices:REGION.vertices"         # or "sphere:x,y,z,r"
//   selected_vertices = 1234
//
// `roi` is an ROI spec (core/roi_spec.hpp); a relative vertices:FILE is
// relative to the region file's directory. Wherever an ROI spec is read
// (`persuade filter --roi`, `persuade render --roi`, a protocol region's
// `roi = ...`), "@REGION.toml" stands for the file's roi.
//
// Thread safety: plain functions (file I/O only).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "persuade/core/camera.hpp"
#include "persuade/core/roi_spec.hpp"

namespace persuade::protocols {

struct RegionFile {
  std::string mesh;  ///< the mesh the region was selected on (may be empty)
  CameraSpec camera;
  RoiSpec roi;  ///< vertices:FILE paths resolved against the region file's directory
  std::int64_t selected_vertices = 0;
};

/// Throws InputError "FILE:LINE: ..." for a missing/malformed file, a
/// missing camera/roi key or a bad spec.
RegionFile read_region_file(const std::filesystem::path& file);

/// Writes `file` (TOML) and, for a vertex selection, the index list beside it
/// (same name with extension .vertices), both atomically. `selected` holds
/// #V flags (1 = selected); ignored when `sphere` is set.
void write_region_file(const std::filesystem::path& file, const std::string& mesh,
                       const CameraSpec& camera, const std::vector<std::uint8_t>& selected,
                       const std::optional<RoiSpec>& sphere);

/// An ROI argument: "@REGION.toml" (relative to `base_dir`) gives the region
/// file's roi and, when `camera` is not null, its camera; anything else is
/// parsed by RoiSpec::parse.
RoiSpec parse_roi_argument(const std::string& text, const std::filesystem::path& base_dir = {},
                           std::optional<CameraSpec>* camera = nullptr);

}  // namespace persuade::protocols
