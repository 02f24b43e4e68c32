#pragma once
// `persuade protocol check`: the paper requires that the two regions of an
// image set have similar shape, size and saliency (section 6.2, "Image
// ordering"). For every region this measures, on the original mesh and its
// rendering through the set's camera:
//   surface_area     sum over the region's vertices of a third of the area
//                    of every incident face (barycentric area), mesh units²
//   pixel_area       visible ROI pixels in the rendered mask
//   aspect           sqrt(largest / smallest eigenvalue) of the mask pixels'
//                    covariance (1 = round, larger = elongated)
//   mean_saliency    mean Lee et al. 2005 mesh saliency over the vertices
// and warns when two regions of a set differ by more than `tolerance`
// (relative to the larger value).
#include <string>
#include <vector>

#include "persuade/core/progress.hpp"
#include "persuade/protocols/protocol.hpp"

namespace persuade::protocols {

struct RegionMeasures {
  std::string image_set;
  std::string region;
  std::int64_t vertices = 0;
  double surface_area = 0;
  std::int64_t pixel_area = 0;
  double aspect = 0;
  double mean_saliency = 0;
};

struct CheckReport {
  std::vector<RegionMeasures> regions;
  std::vector<std::string>
      warnings;  ///< "golfball: pixel_area differs by 31 % (left 5210, right 3590)"
  double tolerance = 0.25;
};

/// Validates by loading (the caller already parsed the file) and measures
/// every region. Throws InputError for regions that select nothing or are
/// not visible; RunError for GL failures.
CheckReport check_protocol(const Protocol& protocol, double tolerance,
                           const std::string& gl_backend, Progress* progress = nullptr);

}  // namespace persuade::protocols
