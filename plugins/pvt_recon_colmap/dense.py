"""A dense step that runs on the CPU: two-view semi-global matching with OpenCV.

COLMAP's PatchMatch stereo needs CUDA, which the PyPI pycolmap wheels lack. In its place,
each chosen pair of posed images is rectified so that its epipolar lines are image rows
(Fusiello's construction: a common orientation whose x axis is the baseline, so a vertical
baseline — an arm raised — works as well as a sideways one), matched with OpenCV's
StereoSGBM (left–right checked, uniqueness and speckle filtered), and every surviving pixel
is triangulated into the site frame. The disparity search is bounded by the sparse model's
points seen in the pair, so the dense points stay within the depths the sparse model found.

Poses are camera centres c [3] and camera-to-world rotations W [3, 3] in the site frame
(camera x right, y down, z forward), as the rover records them and as the aligned SfM
model gives them; K is the pinhole matrix [3, 3] of the run's camera.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Pixels of SGBM window; 5 keeps small relief on close rock faces.
BLOCK_SIZE = 5
#: Share of the sparse disparities' span added on each side of the search range.
DISPARITY_MARGIN = 0.25
#: Pixels whose neighbourhood (the SGBM window) varies less than this (σ, 8-bit DN) are not
#: matched: deep shadow holds little but sensor noise, and SGBM would match the noise.
MIN_TEXTURE_DN = 4.0
#: Widest disparity search, as a share of the image width: a wider one means the sparse
#: points disagree.
MAX_DISPARITY_SHARE = 0.5
MIN_MATCH_COLUMNS = 16  # fewer columns where the disparity window fits, and the pair is not matched
#: A pair is not rectified when a camera would turn more than this to the common
#: orientation: its baseline runs too close to the line of sight for row matching (the
#: default; `pvt reconstruct --dense-max-turn` sets another).
MAX_TURN_DEG = 45.0


class NotRectifiable(ValueError):
    """The pair has no usable baseline for two-view dense matching."""


@dataclass(frozen=True)
class PosedImage:
    """An image on disk and its pose: centre [3] (m), camera-to-world rotation [3, 3]."""

    path: Path
    center: np.ndarray
    rotation: np.ndarray


@dataclass(frozen=True)
class Rectified:
    """A pair rectified to a common orientation `world_from_rect` [3, 3] whose x axis runs
    from the left camera's centre to the right one's (`baseline_m` apart); both rectified
    images share the focal length `f` (px) and the row origin `cy`; `cx` (px) is each
    image's own column origin. The masks are True where a rectified pixel comes from the
    picture (not the border the warp adds)."""

    left: np.ndarray
    right: np.ndarray
    left_mask: np.ndarray
    right_mask: np.ndarray
    world_from_rect: np.ndarray
    origin: np.ndarray
    baseline_m: float
    f: float
    cx: tuple[float, float]
    cy: float

    def triangulate(self, disparity: np.ndarray) -> np.ndarray:
        """World points [N, 3] of every pixel of the left image with a finite disparity
        (px) in `disparity` [H, W]."""
        rows, cols = np.nonzero(np.isfinite(disparity))
        d = disparity[rows, cols] - (self.cx[0] - self.cx[1])
        z = self.f * self.baseline_m / d
        rel = np.stack([(cols - self.cx[0]) * z / self.f, (rows - self.cy) * z / self.f, z], axis=1)
        return self.origin + rel @ self.world_from_rect.T


def rectify(first: PosedImage, second: PosedImage, K: np.ndarray, max_turn_deg: float = MAX_TURN_DEG) -> Rectified:
    """Warp two posed images to a common orientation with horizontal epipolar lines; the
    first becomes the left image (the rectified x axis points from it to the second).
    NotRectifiable when either camera would turn more than `max_turn_deg` to it."""
    import cv2

    images = [_read_grey(p.path) for p in (first, second)]
    baseline = second.center - first.center
    length = float(np.linalg.norm(baseline))
    if length < 1e-9:
        raise NotRectifiable("the two pictures were taken from one place (no baseline)")
    x = baseline / length
    z = first.rotation[:, 2] + second.rotation[:, 2]
    z = z - (z @ x) * x
    z /= np.linalg.norm(z)
    world_from_rect = np.column_stack([x, np.cross(z, x), z])
    height, width = images[0].shape
    f = float(K[0, 0])
    rect_from_cam = [world_from_rect.T @ p.rotation for p in (first, second)]
    turn = max(np.degrees(np.arccos(np.clip(r[2, 2], -1, 1))) for r in rect_from_cam)
    if turn > max_turn_deg:
        raise NotRectifiable(f"the baseline runs within {90 - turn:.0f}° of a line of sight")
    # Column origins that put each camera's optical axis at the image centre; one row origin.
    axes = [r[:, 2] for r in rect_from_cam]
    cx = tuple(width / 2 - f * a[0] / a[2] for a in axes)
    cy = height / 2 - f * float(np.mean([a[1] / a[2] for a in axes]))
    warped, masks = [], []
    full = np.full((height, width), 255, np.uint8)
    for image, r, c in zip(images, rect_from_cam, cx):
        K_new = np.array([[f, 0, c], [0, f, cy], [0, 0, 1]])
        H = K_new @ r @ np.linalg.inv(K)
        warped.append(cv2.warpPerspective(image, H, (width, height), flags=cv2.INTER_LINEAR))
        masks.append(cv2.warpPerspective(full, H, (width, height), flags=cv2.INTER_NEAREST) > 0)
    return Rectified(warped[0], warped[1], masks[0], masks[1], world_from_rect, first.center, length, f,
                     (float(cx[0]), float(cx[1])), float(cy))


def _read_grey(path: Path) -> np.ndarray:
    import cv2

    image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if image is None:
        raise ValueError(f"{path}: not an image OpenCV can read")
    return np.asarray(image)


def disparity_range(rect: Rectified, sparse_points: np.ndarray) -> tuple[int, int] | None:
    """(minDisparity, numDisparities) for SGBM covering the disparities of the sparse points
    that appear in both rectified pictures, with a margin; None when fewer than 3 do."""
    rel = (sparse_points - rect.origin) @ rect.world_from_rect
    rel = rel[rel[:, 2] > 0]  # both cameras share the rectified z axis
    height, width = rect.left.shape
    row = rect.f * rel[:, 1] / rel[:, 2] + rect.cy
    col_left = rect.f * rel[:, 0] / rel[:, 2] + rect.cx[0]
    col_right = rect.f * (rel[:, 0] - rect.baseline_m) / rel[:, 2] + rect.cx[1]
    seen = (row >= 0) & (row < height) & (col_left >= 0) & (col_left < width) & (col_right >= 0) & (col_right < width)
    if seen.sum() < 3:
        return None
    lo, hi = np.percentile((col_left - col_right)[seen], [2, 98])
    pad = DISPARITY_MARGIN * (hi - lo) + 4
    low = int(np.floor(lo - pad))
    span = int(np.ceil((hi + pad - low) / 16.0)) * 16
    widest = 16 * int(MAX_DISPARITY_SHARE * width / 16)
    return low, int(np.clip(span, 16, max(widest, 16)))


def matchable_columns(width: int, low: int, span: int) -> int:
    """Columns of the left image where SGBM can try every disparity of [low, low + span)."""
    return width + min(low, 0) - max(low + span, 0)


def match_pair(rect: Rectified, sparse_points: np.ndarray, num_threads: int = 2) -> np.ndarray:
    """Dense disparity [H, W] (px, NaN where no reliable match) of the left rectified image."""
    import cv2

    search = disparity_range(rect, sparse_points)
    if search is None or matchable_columns(rect.left.shape[1], *search) < MIN_MATCH_COLUMNS:
        # OpenCV sizes its buffers by the columns where the whole disparity window fits;
        # with none (a window near or past the image's width) it asks for a negative size
        return np.full(rect.left.shape, np.nan)
    low, span = search
    cv2.setNumThreads(num_threads)
    channels = 1
    sgbm = cv2.StereoSGBM.create(
        minDisparity=low, numDisparities=span, blockSize=BLOCK_SIZE,
        P1=8 * channels * BLOCK_SIZE**2, P2=32 * channels * BLOCK_SIZE**2,
        disp12MaxDiff=1, uniquenessRatio=15, speckleWindowSize=200, speckleRange=2,
        mode=cv2.STEREO_SGBM_MODE_SGBM_3WAY)
    raw = sgbm.compute(rect.left, rect.right).astype(np.float32) / 16.0
    valid = (raw >= low) & rect.left_mask & _lands_in(rect.right_mask, raw) & _textured(rect.left)
    return np.where(valid, raw, np.nan)


def _textured(image: np.ndarray) -> np.ndarray:
    """True where the local standard deviation over the SGBM window is at least
    `MIN_TEXTURE_DN`."""
    import cv2

    x = image.astype(np.float32)
    window = (BLOCK_SIZE, BLOCK_SIZE)
    mean = cv2.blur(x, window)
    var = cv2.blur(x * x, window) - mean * mean
    return var >= MIN_TEXTURE_DN**2


def _lands_in(mask: np.ndarray, disparity: np.ndarray) -> np.ndarray:
    """True where a left pixel's match (column − disparity) falls inside `mask` [H, W]."""
    h, w = mask.shape
    cols = np.round(np.arange(w)[None, :] - disparity).astype(int)
    inside = (cols >= 0) & (cols < w)
    return inside & mask[np.arange(h)[:, None], np.clip(cols, 0, w - 1)]


def dense_pair(first: PosedImage, second: PosedImage, K: np.ndarray, sparse_points: np.ndarray,
               num_threads: int = 2, stride: int = 1, max_turn_deg: float = MAX_TURN_DEG) -> np.ndarray:
    """World points [N, 3] of one pair's dense match (every `stride`-th pixel each way)."""
    if (second.center - first.center) @ first.rotation[:, 0] < 0:
        first, second = second, first  # keep the rectified pictures upright: left is left
    rect = rectify(first, second, K, max_turn_deg)
    disparity = match_pair(rect, sparse_points, num_threads)
    if stride > 1:
        keep = np.full(disparity.shape, False)
        keep[::stride, ::stride] = True
        disparity = np.where(keep, disparity, np.nan)
    points = rect.triangulate(disparity)
    rel = (points - rect.origin) @ rect.world_from_rect
    return points[rel[:, 2] > 0]


def triangulation_angle_deg(a: np.ndarray, b: np.ndarray, points: np.ndarray) -> float:
    """Median angle (°) the baseline between centres `a` and `b` [3] subtends at `points`."""
    ra, rb = a - points, b - points
    cos = np.sum(ra * rb, axis=1) / (np.linalg.norm(ra, axis=1) * np.linalg.norm(rb, axis=1))
    return float(np.degrees(np.median(np.arccos(np.clip(cos, -1, 1)))))


def choose_pairs(poses: dict[str, tuple[np.ndarray, np.ndarray]], shared: dict[tuple[str, str], np.ndarray],
                 per_image: int = 2, min_shared: int = 10, angle_deg: tuple[float, float] = (2.0, 40.0),
                 ) -> list[tuple[str, str]]:
    """Pairs to match densely: for each image, the `per_image` partners with which it shares
    the most sparse points (at least `min_shared`; `shared[(a, b)]` [N, 3]) at a median
    triangulation angle inside `angle_deg` — enough baseline for depth, not so much that
    the pictures no longer look alike."""
    usable = {pair: len(xyz) for pair, xyz in shared.items() if len(xyz) >= min_shared
              and angle_deg[0] <= triangulation_angle_deg(poses[pair[0]][0], poses[pair[1]][0], xyz) <= angle_deg[1]}
    chosen: set[tuple[str, str]] = set()
    for name in poses:
        partners = sorted(((n, pair) for pair, n in usable.items() if name in pair), reverse=True)
        chosen.update(pair for _, pair in partners[:per_image])
    return sorted(chosen)


def fuse(clouds: list[np.ndarray], voxel_m: float) -> np.ndarray:
    """Merge point clouds [Ni, 3] into one, one mean point per occupied `voxel_m` cube (the
    overlaps of several pairs count once)."""
    points = np.concatenate([c for c in clouds if len(c)] or [np.zeros((0, 3))])
    if len(points) == 0:
        return points
    cells = np.floor(points / voxel_m).astype(np.int64)
    _, inverse, counts = np.unique(cells, axis=0, return_inverse=True, return_counts=True)
    sums = np.zeros((len(counts), 3))
    np.add.at(sums, inverse.ravel(), points)
    return sums / counts[:, None]


def pair_clouds(images: dict[str, PosedImage], K: np.ndarray, pairs: list[tuple[str, str]],
                sparse_of: dict[tuple[str, str], np.ndarray], num_threads: int = 2, stride: int = 1,
                max_turn_deg: float = MAX_TURN_DEG) -> tuple[dict[tuple[str, str], np.ndarray], list[dict[str, object]]]:
    """Each pair's dense points [N, 3] (pairs with none left out) and one record per pair:
    `images`, `points` or the `skipped` reason. `sparse_of[pair]`: the sparse points both
    images see (bounds the disparity search)."""
    clouds: dict[tuple[str, str], np.ndarray] = {}
    records: list[dict[str, object]] = []
    for a, b in pairs:
        try:
            cloud = dense_pair(images[a], images[b], K, sparse_of[(a, b)], num_threads, stride, max_turn_deg)
        except NotRectifiable as exc:
            records.append({"images": [a, b], "points": 0, "skipped": str(exc)})
            continue
        records.append({"images": [a, b], "points": int(len(cloud))})
        if len(cloud):
            clouds[(a, b)] = cloud
    return clouds, records


def densify(images: dict[str, PosedImage], K: np.ndarray, pairs: list[tuple[str, str]],
            sparse_of: dict[tuple[str, str], np.ndarray], num_threads: int = 2,
            stride: int = 1) -> tuple[np.ndarray, list[dict[str, object]]]:
    """Dense points [N, 3] of all `pairs` (image names), fused at the pictures' median pixel
    footprint, and one record per pair (`pair_clouds`)."""
    clouds, records = pair_clouds(images, K, pairs, sparse_of, num_threads, stride)
    if not clouds:
        return np.zeros((0, 3)), records
    footprints = [float(np.median(np.linalg.norm(cloud - images[a].center, axis=1))) / float(K[0, 0])
                  for (a, _), cloud in clouds.items()]
    return fuse(list(clouds.values()), float(np.median(footprints))), records
