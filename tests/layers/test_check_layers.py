#!/usr/bin/env python3
"""The layer checker catches each kind of wrong include (on a made-up tree)."""
import pathlib
import subprocess
import sys
import tempfile
import unittest

CHECKER = pathlib.Path(__file__).with_name("check_layers.py")


def check(files):
    """Runs the checker on a tree of {path: text}; returns (exit code, output)."""
    with tempfile.TemporaryDirectory() as root:
        for name, text in files.items():
            path = pathlib.Path(root, name)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        done = subprocess.run([sys.executable, CHECKER, root], capture_output=True, text=True)
        return done.returncode, done.stdout


class LayerChecker(unittest.TestCase):
    def test_downward_includes_pass(self):
        code, out = check({
            "include/raycast/core/vec3.h": "",
            "include/raycast/scene/sphere.h": '#include "raycast/core/vec3.h"\n',
            "src/io/lz77.h": "",
            "src/io/png.cpp": '#include "io/lz77.h"\n#include "raycast/scene/sphere.h"\n',
            "src/cli/main.cpp": '#include "raycast/io/png.h"\n#include "helper.h"\n',
        })
        self.assertEqual(code, 0, out)

    def expect_violation(self, files, words):
        code, out = check(files)
        self.assertEqual(code, 1, out)
        self.assertIn(words, out)

    def test_upward_include(self):
        self.expect_violation({"include/raycast/core/ray.h": '#include "raycast/render/renderer.h"\n'},
                              "a layer above or beside it")

    def test_sibling_include(self):
        self.expect_violation({"src/accel/bvh.cpp": '#include "raycast/io/png.h"\n'}, "a layer above or beside it")

    def test_concrete_shape_in_accel(self):
        self.expect_violation({"src/accel/scene_bvh.cpp": '#include "raycast/scene/sphere.h"\n'},
                              "concrete shape")

    def test_internal_header_of_another_layer(self):
        self.expect_violation({"src/render/explain.cpp": '#include "io/lz77.h"\n'}, "internal to io")

    def test_file_outside_the_layers(self):
        self.expect_violation({"src/loose.cpp": ""}, "outside every layer folder")


if __name__ == "__main__":
    unittest.main()
