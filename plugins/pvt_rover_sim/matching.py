"""How well two pictures match with SIFT (pycolmap): a check that the renderer gives
structure-from-motion enough texture. Used by the tests and `pvt bench render --sift`."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np


def sift_matches(image_a: np.ndarray, image_b: np.ndarray, max_features: int = 8192) -> dict[str, int]:
    """SIFT features per image, raw matches, and matches that survive COLMAP's two-view
    geometric verification, for two uint8 pictures [H, W]."""
    import pycolmap
    from PIL import Image

    with tempfile.TemporaryDirectory(prefix="pvt-sift-") as tmp:
        root = Path(tmp)
        (root / "images").mkdir()
        for name, pixels in (("a.png", image_a), ("b.png", image_b)):
            Image.fromarray(pixels).save(root / "images" / name)
        database = root / "database.db"
        extraction = pycolmap.FeatureExtractionOptions()
        extraction.sift.max_num_features = max_features
        extraction.num_threads = 1
        pycolmap.extract_features(database, root / "images", extraction_options=extraction,
                                  camera_mode=pycolmap.CameraMode.SINGLE, device=pycolmap.Device.cpu)
        matching = pycolmap.FeatureMatchingOptions()
        matching.num_threads = 1
        pycolmap.match_exhaustive(database, matching_options=matching, device=pycolmap.Device.cpu)
        db = pycolmap.Database.open(database)
        try:
            ids = {img.name: img.image_id for img in db.read_all_images()}
            a, b = ids["a.png"], ids["b.png"]
            out = {
                "features_a": int(db.num_keypoints_for_image(a)),
                "features_b": int(db.num_keypoints_for_image(b)),
                "matches": int(len(db.read_matches(a, b))) if db.exists_matches(a, b) else 0,
                "verified": int(len(db.read_two_view_geometry(a, b).inlier_matches))
                if db.exists_two_view_geometry(a, b) else 0,
            }
        finally:
            db.close()
    return out
