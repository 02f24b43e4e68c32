#include "persuade/protocols/region_file.hpp"

#include <sstream>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "toml_section.hpp"

namespace persuade::protocols {
namespace fs = std::filesystem;

RegionFile read_region_file(const fs::path& file) {
  const std::string text = read_file(file);
  toml::table root;
  try {
    root = toml::parse(text, file.string());
  } catch (const toml::parse_error& e) {
    SourceLocation loc{file.string(), {}, {}};
    if (e.source().begin.line > 0) loc.line = e.source().begin.line;
    throw InputError(loc, std::string(e.description()));
  }
  detail::Section s(root, "", file.string());
  RegionFile region;
  region.mesh = s.string("mesh", "");
  const std::string camera = s.required_string("camera");
  try {
    region.camera = CameraSpec::parse(camera);
  } catch (const InputError& e) {
    s.fail("camera", e.message());
  }
  const std::string roi = s.required_string("roi");
  try {
    region.roi = RoiSpec::parse(roi);
  } catch (const InputError& e) {
    s.fail("roi", e.message());
  }
  if (region.roi.kind == RoiKind::vertices && fs::path(region.roi.file).is_relative()) {
    region.roi.file = (file.parent_path() / region.roi.file).string();
  }
  region.selected_vertices = s.integer("selected_vertices", 0, 0, 1LL << 40);
  s.finish();
  return region;
}

void write_region_file(const fs::path& file, const std::string& mesh, const CameraSpec& camera,
                       const std::vector<std::uint8_t>& selected,
                       const std::optional<RoiSpec>& sphere) {
  std::int64_t count = 0;
  std::string roi;
  std::ostringstream list;
  if (sphere) {
    roi = sphere->to_string();
    for (auto flag : selected) count += flag != 0 ? 1 : 0;
  } else {
    const fs::path vertex_file = fs::path(file).replace_extension(".vertices");
    list << "# vertices of the region in " << file.filename().string() << " (0-based)\n";
    for (std::size_t i = 0; i < selected.size(); ++i) {
      if (selected[i] == 0) continue;
      list << i << '\n';
      ++count;
    }
    roi = "vertices:" + vertex_file.filename().string();
  }
  // TOML basic strings: quotes and backslashes escaped.
  const auto quoted = [](const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out + "\"";
  };
  std::ostringstream toml;
  toml << "# Region of interest from `persuade select` (docs/select.md)\n"
       << "mesh = " << quoted(mesh) << "\n"
       << "camera = " << quoted(camera.to_string()) << "\n"
       << "roi = " << quoted(roi) << "\n"
       << "selected_vertices = " << count << "\n";
  if (!sphere) write_file_atomically(fs::path(file).replace_extension(".vertices"), list.str());
  write_file_atomically(file, toml.str());
}

RoiSpec parse_roi_argument(const std::string& text, const fs::path& base_dir,
                           std::optional<CameraSpec>* camera) {
  if (text.empty() || text.front() != '@') return RoiSpec::parse(text);
  fs::path file(text.substr(1));
  if (file.is_relative() && !base_dir.empty()) file = base_dir / file;
  RegionFile region = read_region_file(file);
  if (camera != nullptr) *camera = region.camera;
  return region.roi;
}

}  // namespace persuade::protocols
