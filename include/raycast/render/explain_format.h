#pragma once
#include <string>

#include "raycast/render/explain.h"

namespace raycast {

// `raycast explain`'s report for people: the pixel convention, the camera,
// per sample the ray, every object tested, the hit and its shading; then the
// colour and the stored bytes. Positions are "FILE:LINE:COL".
std::string explanationText(const PixelExplanation& explanation);

// The same as one JSON object; README ("Debugging a pixel") lists its keys.
// Numbers are written shortest-exact (std::to_chars), null where none.
std::string explanationJson(const PixelExplanation& explanation);

}  // namespace raycast
