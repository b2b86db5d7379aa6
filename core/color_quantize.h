// Full-colour frames (the GL renderer's) to one palette-indexed GIF animation.
//
// One global palette for all frames, so a pixel whose colour does not change between frames keeps
// its index and gif_writer's crop-to-changes stores only the moving figure. For the same reason
// there is no dithering: error diffusion makes a still background's indices depend on what moves
// elsewhere in the frame, so every frame would differ almost everywhere (bigger files, shimmer).
//
// Palette: when all frames together have at most max_colours distinct colours, exactly those
// colours (in order of first appearance, so frame 0's top-left colour, usually the background, is
// index 0: GIF's background colour index). Otherwise median cut: a histogram of colours at 5 bits
// per channel, boxes split at the pixel-weighted median of their longest axis, the box with the
// largest pixel count * longest-axis extent split first, each entry the mean colour of its box's
// pixels. Every pixel then gets its nearest palette entry (squared RGB distance, lowest index on a
// tie). Deterministic: the same frames give the same bytes.
#pragma once

#include <vector>

#include "core/gif_writer.h"
#include "core/rgb_image.h"

namespace xmogen {

// Frames and palette of a GIF; the other fields keep GifAnimation's defaults (set delays_cs or
// default_delay_cs before encoding). Throws std::invalid_argument naming the field when
// max_colours is outside [2, 256], frames is empty, or a frame is empty, has a byte count other
// than width * height * 3, or differs in size from frames[0].
GifAnimation quantizeFrames(const std::vector<RgbImage>& frames, int max_colours = 256);

}  // namespace xmogen
