#pragma once
#include <string_view>
#include <vector>

namespace raycast {

// `raycast explain SCENE.txt X Y [--spp N] [--seed S] [--sample K] [--size W H]
// [--accel bvh|none] [--json]`: writes the pixel's explanation to standard
// output and returns the exit code. Throws UsageError for a bad command line.
int runExplain(const std::vector<std::string_view>& args);

}  // namespace raycast
