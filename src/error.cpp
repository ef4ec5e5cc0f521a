#include "raycast/error.h"

namespace raycast {

std::string FileLoc::str() const {
    std::string out(file);
    out.append(":").append(std::to_string(line)).append(":").append(std::to_string(column));
    return out;
}

}  // namespace raycast
