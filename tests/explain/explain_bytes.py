"""explain's bytes are the render's: for random pixels of SCENE, under several
option sets, `raycast explain --json` reports exactly the bytes of a real
render's BMP. Also: the JSON names the objects and lines the text form does,
and every object's file:line:col points at its keyword in the scene file.

usage: explain_bytes.py RAYCAST SCENE WORKDIR"""
import json
import os
import random
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import Bmp, report  # noqa: E402

OPTION_SETS = [
    [],
    ["--spp", "5", "--seed", "3"],
    ["--spp", "4", "--size", "37", "23"],
    ["--size", "53", "41", "--accel", "none"],
]
PIXELS_PER_SET = 6


def run(args):
    result = subprocess.run(args, capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (result.returncode, " ".join(args), result.stderr))
    return result.stdout


def check_keyword(scene_lines, keywords, line, column, failures):
    text = scene_lines[line - 1][column - 1:] if line > 0 else ""
    if not any(text.startswith(k) for k in keywords):
        failures.append("%s at %d:%d reads %r" % ("/".join(keywords), line, column, text[:20]))


def check_keywords(explanation, scene_lines, failures):
    """Each object's, light's, material's and the background's line:col is where its keyword is written."""
    background = explanation["background"]
    if background["line"] > 0:
        check_keyword(scene_lines, ["Background"], background["line"], background["column"], failures)
    for sample in explanation["samples"]:
        for obj in sample["objects"]:
            for step in obj["path"]:
                check_keyword(scene_lines, [step["kind"]], step["line"], step["column"], failures)
        hit = sample["hit"]
        if hit:
            check_keyword(scene_lines, ["Material", "PhongMaterial"], hit["material_line"], hit["material_column"],
                          failures)
            for light in hit["lights"]:
                check_keyword(scene_lines, [light["kind"]], light["line"], light["column"], failures)


def check_text_matches(raycast, scene, x, y, options, explanation, failures):
    """The text form names the same nearest object, material line and bytes."""
    text = run([raycast, "explain", scene, str(x), str(y)] + options)
    sample = explanation["samples"][0]
    nearest = [o for o in sample["objects"] if o["nearest"]]
    lines = text.splitlines()
    marked = [lines[i - 1].split()[0] for i, line in enumerate(lines) if "<- nearest" in line]
    expected = ["%s:%d:%d" % (explanation["scene"], o["line"], o["column"]) for o in nearest]
    if marked[:1] != expected[:1]:
        failures.append("text marks %s nearest, JSON %s" % (marked, expected))
    bytes_line = "bytes %d %d %d (R G B)" % tuple(explanation["bytes"])
    if bytes_line not in lines:
        failures.append("text lacks %r" % bytes_line)
    if sample["hit"]:
        wanted = "    material %d (%s:%d:%d)" % (sample["hit"]["material"], explanation["scene"],
                                              sample["hit"]["material_line"], sample["hit"]["material_column"])
        if wanted not in lines:
            failures.append("text lacks %r" % wanted)


def main():
    raycast, scene, workdir = sys.argv[1:4]
    os.makedirs(workdir, exist_ok=True)
    with open(scene) as f:
        scene_lines = f.read().splitlines()
    rng = random.Random(os.path.basename(scene))
    failures = []
    checked = 0
    with tempfile.TemporaryDirectory(dir=workdir) as tmp:
        for n, options in enumerate(OPTION_SETS):
            image_path = os.path.join(tmp, "render%d.bmp" % n)
            run([raycast, "--quiet", "--threads", "2", scene, image_path] + options)
            image = Bmp(image_path)
            pixels = [(0, 0), (image.width - 1, image.height - 1)]
            pixels += [(rng.randrange(image.width), rng.randrange(image.height)) for _ in range(PIXELS_PER_SET)]
            for x, y in pixels:
                explanation = json.loads(run([raycast, "explain", scene, str(x), str(y), "--json"] + options))
                got, want = tuple(explanation["bytes"]), image.rgb(x, y)
                checked += 1
                if got != want:
                    failures.append("%s (%d, %d): explain says %s, the render has %s" % (options, x, y, got, want))
                if explanation["pixel"]["row_from_top"] != image.height - 1 - y:
                    failures.append("(%d, %d): row_from_top %d" % (x, y, explanation["pixel"]["row_from_top"]))
                check_keywords(explanation, scene_lines, failures)
                if n == 0:
                    check_text_matches(raycast, scene, x, y, options, explanation, failures)
    return report(failures, "%d pixels checked" % checked)


if __name__ == "__main__":
    sys.exit(main())
