#pragma once
// Fig. 4 of the paper for a protocol: per image set and region, the change
// of per-vertex mesh saliency (Lee et al. 2005) that the persuasion filter
// makes (filtered minus original, one saliency scale eps for both meshes),
// rendered through the image set's camera and colour-mapped (blue = less
// salient, white = unchanged, red = more; grey background; the scale is
// symmetric at the largest |change| over visible vertices).
//
// Cached: DIR/saliency-change.json holds a hash of everything the images
// depend on; a second call with the same protocol reuses the PNGs.
//
// Thread safety: creates its own offscreen GL context; call from one thread.
#include <filesystem>
#include <string>
#include <vector>

#include "persuade/core/progress.hpp"
#include "persuade/protocols/protocol.hpp"

namespace persuade::protocols {

struct SaliencyChangeImage {
  std::string image_set;
  std::string region;
  std::filesystem::path png;
  double max_abs_change = 0;       ///< saliency units at full colour
  double roi_mean_change = 0;      ///< mean change over the region's vertices
  double outside_mean_change = 0;  ///< mean change over all other vertices
};

/// Writes DIR/fig4-<set>-<region>.png for every region of every image set.
/// Throws InputError / RunError as build_stimuli does.
std::vector<SaliencyChangeImage> render_saliency_change(const Protocol& protocol,
                                                        const std::filesystem::path& dir,
                                                        Progress& progress);

}  // namespace persuade::protocols
