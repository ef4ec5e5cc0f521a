// `raycast merge OUT TILE...`: the tiles of one render back into its image.
#include "commands.h"
#include "raycast/core/error.h"
#include "raycast/io/image_format.h"
#include "raycast/io/output_set.h"
#include "raycast/io/tile_merge.h"

namespace raycast::cli {

namespace {

// `format`: where --format goes (OUT's format when it is a stream).
Command makeMergeCommand(std::optional<ImageFormat>& format) {
    return Command{
        "merge",
        "OUT TILE...",
        {{"--format", "bmp|png|ppm", 1, {},
          "the format of OUT when it is -, or a FIFO or device whose name\nhas no extension (default bmp); for any other name it must\nagree with the extension",
          [&format](const Args& v) { format = imageFormatValue(v[0]); }}},
        "Assembles the tiles of one render (raycast --tile K/N) into OUT (.bmp, .png, .ppm or -),\n"
        "pixel for pixel the image of the whole render; refuses tiles that are missing, given twice,\n"
        "damaged, or from another scene, size or setting (exit 3).\n"};
}

}  // namespace

const Command& mergeCommand() {
    static std::optional<ImageFormat> unused;
    static const Command command = makeMergeCommand(unused);
    return command;
}

int runMerge(const Args& args) {
    std::optional<ImageFormat> given;
    const Args operands = parseOptions(makeMergeCommand(given), args);
    if (operands.size() < 2) throw UsageFailure{"merge needs OUT (.bmp, .png, .ppm or -) and at least one tile"};
    const std::string out(operands[0]);
    OutputSet outputs;
    outputs.add(out, "OUT");
    const std::vector<std::string> names(operands.begin() + 1, operands.end());
    for (const std::string& name : names) outputs.refuseInput(name, "the tile");
    const ImageFormat format = outputs.imageFormatOf(0, given);
    setStage("merging the tiles");
    stageImage(outputs, 0, mergeTileFiles(names), format);
    outputs.commit();
    return 0;
}

}  // namespace raycast::cli
