// `raycast merge OUT TILE...`: the tiles of one render back into its image.
#include "commands.h"
#include "raycast/bmp.h"
#include "raycast/output_set.h"
#include "raycast/tile_merge.h"

namespace raycast::cli {

const Command& mergeCommand() {
    static const Command command{
        "merge",
        "OUT.bmp|- TILE...",
        {},
        "Assembles the tiles of one render (raycast --tile K/N) into OUT, byte for byte the\n"
        "image of the whole render; refuses tiles that are missing, given twice, or from\n"
        "another scene, size or setting (exit 3).\n"};
    return command;
}

int runMerge(const Args& args) {
    const Args operands = parseOptions(mergeCommand(), args);
    if (operands.size() < 2) throw UsageFailure{"merge needs OUT.bmp and at least one tile"};
    OutputSet outputs;
    outputs.add(std::string(operands[0]), "OUT");
    const std::vector<std::string> names(operands.begin() + 1, operands.end());
    for (const std::string& name : names) outputs.refuseInput(name, "the tile");
    setStage("merging the tiles");
    outputs.stage(0, encodeBmp(mergeTileFiles(names)));
    outputs.commit();
    return 0;
}

}  // namespace raycast::cli
