#pragma once
/// Helpers around the renderer: placing simulated targets on the ground, and drawing boxes.
#include <span>

#include "flyloc/core/image.hpp"
#include "flyloc/core/records.hpp"
#include "flyloc/sim/scenario.hpp"

namespace flyloc::render {

/// The scenario with every target standing on the ground: centre height = height_m / 2 and no
/// vertical speed (the renderer's convention, docs/renderer.md).
[[nodiscard]] sim::Scenario ground_targets(sim::Scenario scenario);

struct BoxStyle {
  unsigned char b = 0, g = 0, r = 255;
  int thickness = 2;
  bool dashed = false;  ///< dashed outline, so styles differ without colour
  bool label = true;    ///< draw the id above the box
};

/// A copy of the image with the boxes drawn (ids as labels).
[[nodiscard]] ImageBGR draw_boxes(const ImageBGR& image, std::span<const Detection> boxes,
                                  const BoxStyle& style = {});

}  // namespace flyloc::render
