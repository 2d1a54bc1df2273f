#!/usr/bin/python3
"""tools/check_layers.py on a copy of core/ and capture/: the tree as it is passes, and each
planted wrong-way include (or a cycle planted in core/layers.txt) fails it, named."""
import pathlib
import shutil
import sys
import tempfile
import unittest

ROOT = pathlib.Path(sys.argv.pop(1) if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[2])
sys.path.insert(0, str(ROOT / "tools"))
import check_layers  # noqa: E402


class CheckLayersTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = pathlib.Path(self.tmp.name)
        for tree in ("core", "capture"):
            shutil.copytree(ROOT / tree, self.root / tree)

    def tearDown(self):
        self.tmp.cleanup()

    def plant(self, rel, line):
        path = self.root / rel
        path.write_text(path.read_text() + "\n" + line + "\n")

    def assert_fails_naming(self, *fragments):
        errors = check_layers.check(self.root)
        self.assertTrue(errors, "the planted include was not caught")
        joined = "\n".join(errors)
        for fragment in fragments:
            self.assertIn(fragment, joined)

    def test_the_tree_as_it_is_passes(self):
        self.assertEqual(check_layers.check(self.root), [])

    def test_an_allowed_include_still_passes(self):
        self.plant("core/shape/shape_methods.h", '#include "core/model/face_model.h"')
        self.assertEqual(check_layers.check(self.root), [])

    def test_a_lower_layer_including_a_higher_one_fails(self):
        self.plant("core/model/face_model.h", '#include "core/shape/shape_methods.h"')
        self.assert_fails_naming("core/model/face_model.h", "layer 'model' may not use 'shape'")

    def test_a_side_step_between_unrelated_layers_fails(self):
        # texture and database are both above render, but texture does not use database.
        self.plant("core/texture/view_blend.cpp", '#include "core/database/head_database.h"')
        self.assert_fails_naming("core/texture/view_blend.cpp", "layer 'texture' may not use 'database'")

    def test_core_including_grpc_or_generated_proto_fails(self):
        self.plant("core/common/paths.cpp", "#include <grpcpp/grpcpp.h>")
        self.plant("core/avatar/avatar_glb.cpp", '#include "headcast/v1/headcast.pb.h"')
        self.assert_fails_naming("core/common/paths.cpp", "gRPC", "core/avatar/avatar_glb.cpp", "generated proto")

    def test_core_including_the_service_fails(self):
        self.plant("core/avatar/incremental_avatar.cpp", '#include "service/pipeline.h"')
        self.assert_fails_naming("core/avatar/incremental_avatar.cpp", "service")

    def test_dlib_outside_its_translation_unit_fails(self):
        self.plant("core/landmarks/head_pose.cpp", "#include <dlib/image_processing.h>")
        self.assert_fails_naming("core/landmarks/head_pose.cpp", "dlib")

    def test_capture_including_face_code_fails(self):
        self.plant("capture/frame_decode.cpp", '#include "core/landmarks/head_pose.h"')
        self.assert_fails_naming("capture/frame_decode.cpp", "capture/ knows nothing of faces")

    def test_a_cycle_in_the_layer_list_fails(self):
        layers = self.root / "core" / "layers.txt"
        layers.write_text(layers.read_text().replace("\nmodel: common", "\nmodel: common render"))
        self.assert_fails_naming("'model' names 'render', which is not a layer above it")

    def test_a_folder_missing_from_the_layer_list_fails_with_the_line_to_add(self):
        (self.root / "core" / "newlayer").mkdir()
        (self.root / "core" / "newlayer" / "thing.h").write_text('#include "core/model/face_model.h"\n')
        self.assert_fails_naming("core/newlayer/ is not in core/layers.txt", "'newlayer: model'")


if __name__ == "__main__":
    unittest.main()
