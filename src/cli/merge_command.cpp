// `raycast merge OUT TILE...`: the tiles of one render back into its image.
#include "commands.h"
#include "raycast/io/image_format.h"
#include "raycast/io/output_set.h"
#include "raycast/io/tile_merge.h"

namespace raycast::cli {

const Command& mergeCommand() {
    static const Command command{
        "merge",
        "OUT TILE...",
        {},
        "Assembles the tiles of one render (raycast --tile K/N) into OUT (.bmp, .png, .ppm or -),\n"
        "pixel for pixel the image of the whole render; refuses tiles that are missing, given twice, or from\n"
        "another scene, size or setting (exit 3).\n"};
    return command;
}

int runMerge(const Args& args) {
    const Args operands = parseOptions(mergeCommand(), args);
    if (operands.size() < 2) throw UsageFailure{"merge needs OUT.bmp and at least one tile"};
    const std::string out(operands[0]);
    OutputSet outputs;
    outputs.add(out, "OUT");
    const std::vector<std::string> names(operands.begin() + 1, operands.end());
    for (const std::string& name : names) outputs.refuseInput(name, "the tile");
    const ImageFormat format = outputFormat(out, std::nullopt, outputs.isStream(0));
    setStage("merging the tiles");
    stageImage(outputs, 0, mergeTileFiles(names), format);
    outputs.commit();
    return 0;
}

}  // namespace raycast::cli
