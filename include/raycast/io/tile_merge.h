#pragma once
#include <string>
#include <vector>

#include "raycast/core/image.h"

namespace raycast {

// `raycast merge`: reads the tile files' headers, checks that they are one
// render (checkTileSet), then reads each band's pixels straight into place:
// the image and nothing else of the size of the tiles is held in memory.
RgbImage mergeTileFiles(const std::vector<std::string>& fileNames);

}  // namespace raycast
