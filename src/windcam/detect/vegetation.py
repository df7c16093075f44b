"""A training-free crown detector: foliage by colour and texture, crowns by morphology.

For footage with no annotated frames and no trained weights. Per frame, at
``work_width`` px, the sky is found first: bright, smooth, not green, connected to the top;
the horizon in each column is its lowest sky pixel (:func:`foliage_mask`). Then one of two
routes:

*Landscape* (the frame has a level horizon: sky, haze, hills and ground lie in bands):

1. each row's background colour is its median (CIELAB), taken again without the pixels
   that stood out; a pixel's *contrast* is its distance to the nearest background of its
   row or of the rows ``row_span_px`` around it (a hill's crest rises and falls);
2. crown pixels contrast by ``contrast_min`` and are greener (lower a*) than that
   background; closing, connected components (:func:`landscape_regions`);
3. each region grows into the pixels around it that are nearer its own mean colour than
   their background (:func:`grow`: a pale crown's lower half in front of greener grass is
   not greener than its background, but it is the colour of the crown above it); one box
   per region;
4. confidence from the box's fill and shape, its mean contrast and greenness, lowered for
   small regions and for boxes on the frame's edge (:func:`score_regions`);
5. two more sets of crowns are offered at a fraction of their confidence: each region's
   two colour parts (:func:`colour_parts`: overlapping crowns seldom share a colour), at
   ``colour_split_weight``, and the regions found at the higher ``contrast_steps``, at
   ``step_weight`` (touching crowns part where the contrast between them dips).

*Close-up* (no level horizon: a crown filling the frame, sky behind it):

1. *foliage*: excess green ``2g − r − b`` of the chromaticities above ``exg_min`` (leaves,
   green or yellowing), or far in colour from the sky in its row (pale or sunlit crowns);
2. opening (drops trunks and twigs), closing (joins a crown's leaves), connected
   components, and a distance-transform watershed that splits touching crowns
   (:func:`crowns`);
3. confidence from the share of foliage inside the box and the box's shape.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy import ndimage

from windcam.detect.boxes import nms
from windcam.detect.config import DetectConfig, VegetationConfig
from windcam.detect.detections import Detections

__all__ = ["RowContrast", "VegetationDetector", "colour_parts", "crowns", "foliage_mask", "grow", "landscape_crowns",
           "landscape_regions", "regions", "row_contrast", "score_regions"]


def _odd(n: float) -> int:
    return max(int(n) | 1, 1)


def foliage_mask(frame: np.ndarray, cfg: VegetationConfig) -> tuple[np.ndarray, np.ndarray | None]:
    """Crown-candidate pixels of a (H, W, 3) uint8 BGR frame, sky and ground removed.

    Parameters
    ----------
    frame : ndarray, shape (H, W, 3), uint8
        A BGR frame; the detector works at ``cfg.work_width`` (blur and texture windows are in px).
    cfg : VegetationConfig
        ``exg_min`` and ``texture_min`` find the sky; ``sky_colour_dist`` and
        ``ground_colour_dist`` the crowns in front of sky and ground.

    Returns
    -------
    mask : ndarray, shape (H, W), bool
        True for foliage: green, or unlike the sky in its row, and not sky; below the
        horizon only where unlike its row's ground.
    horizon : ndarray, shape (W,), float32, or None
        The horizon row of each column, px, where the frame has a level one.
    """
    sky, horizon, green = _sky_and_horizon(frame, cfg)
    return _foliage(frame, sky, horizon, green, cfg), horizon


def _foliage(frame: np.ndarray, sky: np.ndarray, horizon: np.ndarray | None, green: np.ndarray,
             cfg: VegetationConfig) -> np.ndarray:
    """:func:`foliage_mask`'s mask, given :func:`_sky_and_horizon`'s results."""
    lab = cv2.cvtColor(cv2.GaussianBlur(frame, (0, 0), 2.0), cv2.COLOR_BGR2LAB).astype(np.float32)
    unlike_sky = _far_from_rows(lab, sky, cfg.sky_colour_dist)
    foliage = ~sky & (green | unlike_sky)  # by colour: texture also rings the horizon
    if horizon is None:
        return foliage  # no ground band: a close-up, or sky down to the frame's bottom
    ground = np.arange(frame.shape[0])[:, None] > horizon[None, :] + 2
    # in front of the ground, a crown differs in colour from its row's ground
    in_front = _far_from_rows(lab, ground, cfg.ground_colour_dist)
    return foliage & (~ground | in_front)


def _sky_and_horizon(frame: np.ndarray, cfg: VegetationConfig) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """The sky (H, W) bool, the horizon row of each column (W,) or ``None``, and the green
    pixels (H, W) bool of a BGR frame."""
    f = frame.astype(np.float32)
    b, g, r = f[..., 0], f[..., 1], f[..., 2]
    exg = (2 * g - r - b) / (r + g + b + 1.0)
    grey = cv2.GaussianBlur(cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY).astype(np.float32), (0, 0), 1.0)
    texture = cv2.blur(np.abs(cv2.Laplacian(grey, cv2.CV_32F, ksize=3)), (5, 5))  # sensor noise blurred away
    sky = _sky(~(exg > cfg.exg_min) & (texture < cfg.texture_min))
    return sky, _horizon(sky), (exg > cfg.exg_min) & (grey > 12)


def _sky(smooth: np.ndarray) -> np.ndarray:
    """Smooth, not green regions connected to the top of the frame. Bool (H, W)."""
    smooth = cv2.morphologyEx(smooth.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    _, labels = cv2.connectedComponents(smooth, connectivity=4)
    top = np.unique(labels[0][labels[0] > 0])
    return np.isin(labels, top) if len(top) else np.zeros(smooth.shape, bool)


def _horizon(sky: np.ndarray) -> np.ndarray | None:
    """The horizon row of each column (W,), or ``None`` when the frame has no level horizon
    across most of its width (a close-up).

    A column's horizon is its lowest sky pixel (hills and hedges rise and fall). Where a
    crown hides the sky that pixel is the crown's top, well above the horizon around it
    (the lowest sky pixel over a quarter of the frame width): such columns take the
    horizon interpolated from their neighbours.
    """
    h, w = sky.shape
    lowest = np.where(sky, np.arange(h)[:, None], -1).max(axis=0).astype(np.float32)  # -1: no sky
    k = _odd(w / 4)
    around = cv2.dilate(lowest[None, :], np.ones((1, k), np.uint8), borderType=cv2.BORDER_REPLICATE)[0]
    seen = around >= 0
    if seen.mean() < 0.6:
        return None
    q1, q3 = np.percentile(around[seen], [25, 75])
    if q3 - q1 > 0.15 * h or np.median(around[seen]) > 0.95 * h:
        return None
    level = (lowest >= 0) & (lowest >= around - 0.06 * h)  # the horizon itself, not a crown top
    cols = np.arange(w)
    if not level.any():
        return np.where(seen, around, h)
    return np.interp(cols, cols[level], lowest[level]).astype(np.float32)


def _far_from_rows(lab: np.ndarray, region: np.ndarray, dist: float) -> np.ndarray:
    """Pixels whose colour (CIELAB) is more than ``dist`` from the typical colour of
    ``region`` in their row (rows without any: the nearest row that has some). Bool (H, W)."""
    h = lab.shape[0]
    have = region.any(axis=1)
    if not have.any():
        return np.ones(region.shape, bool)
    typical = np.zeros((h, 3), np.float32)
    for y in np.nonzero(have)[0]:
        typical[y] = np.median(lab[y][region[y]], axis=0)
    rows = np.arange(h)
    known = rows[have]
    nearest = known[np.clip(np.searchsorted(known, rows), 0, len(known) - 1)]
    typical = typical[nearest]
    return np.linalg.norm(lab - typical[:, None, :], axis=2) > dist


def crowns(mask: np.ndarray, cfg: VegetationConfig, horizon: np.ndarray | None = None
           ) -> tuple[np.ndarray, np.ndarray]:
    """Crown boxes and their foliage fill from a foliage mask (the close-up route).

    The mask is opened (``open_frac``) and closed (``close_frac``); components of at least
    ``min_area_frac`` of the frame are split by a distance-transform watershed
    (``split_min_dist_frac``). With a ``horizon`` (W,), a component must reach up to it
    (patches of the ground are not crowns); slivers under 4 % of the frame height are
    dropped. Each crown's box leaves out its trunk: rows below the widest one and narrower
    than a quarter of it.

    Parameters
    ----------
    mask : ndarray, shape (H, W), bool
        Foliage pixels (:func:`foliage_mask`).
    cfg : VegetationConfig
        The close-up fields.
    horizon : ndarray, shape (W,), optional
        The horizon row of each column, px; None (default) for a frame without a level one.

    Returns
    -------
    xyxy : ndarray, shape (n, 4), float32
        Boxes ``x1, y1, x2, y2`` in the mask's pixels (``x2``, ``y2`` exclusive).
    fill : ndarray, shape (n,), float32
        Share of each box that ``mask`` covers, in [0, 1].
    """
    h, w = mask.shape
    m: np.ndarray = mask.astype(np.uint8)
    k_open = _odd(w * cfg.open_frac)
    k_close = _odd(w * cfg.close_frac)
    m = cv2.morphologyEx(m, cv2.MORPH_OPEN, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k_open, k_open)))
    m = cv2.morphologyEx(m, cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k_close, k_close)))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(m, connectivity=8)
    min_area = cfg.min_area_frac * h * w
    boxes, fills = [], []
    for i in range(1, n):
        if stats[i, cv2.CC_STAT_AREA] < min_area:
            continue
        for part in _split(labels == i, cfg):
            box = _crown_box(part, min_area, horizon)
            if box is None:
                continue
            area = (box[2] - box[0]) * (box[3] - box[1])
            boxes.append(box)
            fills.append(float(mask[box[1]:box[3], box[0]:box[2]].sum()) / area)
    return np.array(boxes, np.float32).reshape(-1, 4), np.array(fills, np.float32)


def _crown_box(part: np.ndarray, min_area: float, horizon: np.ndarray | None) -> tuple[int, int, int, int] | None:
    ys, xs = np.nonzero(part)
    if len(xs) < min_area:
        return None
    h = part.shape[0]
    if ys.max() - ys.min() < 0.04 * h:
        return None  # a sliver: a hill's crest, a strip of haze
    if horizon is not None and ys.min() > horizon[int(np.median(xs))] + 0.02 * h:
        return None  # starts below the horizon: a patch of the ground
    widths = part.sum(axis=1)
    widest = int(np.argmax(widths))
    rows = np.nonzero(widths >= widths[widest] / 4)[0]
    bottom = rows[rows >= widest].max()  # the trunk below the crown is left out
    keep = ys <= bottom
    return int(xs[keep].min()), int(ys.min()), int(xs[keep].max()) + 1, int(bottom) + 1


def _split(component: np.ndarray, cfg: VegetationConfig) -> list[np.ndarray]:
    """One component as one or more crowns: watershed from the distance transform's maxima."""
    comp = component.astype(np.uint8)
    # the frame's edge bounds a crown cut by it: without the border, a component that fills the
    # frame has no background pixel and its distances are "infinite"
    dist = cv2.distanceTransform(cv2.copyMakeBorder(comp, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0),
                                 cv2.DIST_L2, 5)[1:-1, 1:-1]
    radius = float(dist.max())
    min_dist = max(cfg.split_min_dist_frac * radius, 2.0)
    k = _odd(2 * min_dist + 1)
    peaks = (dist >= cv2.dilate(dist, np.ones((k, k), np.uint8))) & (dist > 0.5 * radius)
    n_seeds, seeds = cv2.connectedComponents(peaks.astype(np.uint8))
    if n_seeds <= 2:  # background + one seed
        return [component]
    markers = seeds.astype(np.int32) + 1  # 1 = unknown area's background label below
    markers[comp == 0] = 1
    markers[(comp == 1) & (seeds == 0)] = 0
    relief = cv2.cvtColor(cv2.normalize(-dist, None, 0, 255, cv2.NORM_MINMAX).astype(np.uint8), cv2.COLOR_GRAY2BGR)
    cv2.watershed(relief, markers)
    return [(markers == s) & component for s in range(2, n_seeds + 1)]


#: ΔE from the first row medians above which a pixel is left out of the second (the crowns
#: themselves would pull a row's median towards them)
_STANDS_OUT = 8.0


def _lab(frame: np.ndarray, blur_px: float) -> np.ndarray:
    """CIELAB of a BGR uint8 frame, float32 (H, W, 3): L on 0–100, a* and b* centred on 0."""
    lab = cv2.cvtColor(cv2.GaussianBlur(frame, (0, 0), blur_px), cv2.COLOR_BGR2LAB).astype(np.float32)
    lab[..., 0] *= 100 / 255
    lab[..., 1:] -= 128
    return lab


def _row_medians(lab: np.ndarray, exclude: np.ndarray | None) -> np.ndarray:
    """Median colour (H, 3) of each row, leaving out ``exclude`` where a fifth of the row remains."""
    h, w = lab.shape[:2]
    everything = np.median(lab, axis=1)
    if exclude is None:
        return everything
    keep = (~exclude).sum(axis=1)
    ordered = np.sort(np.where(exclude[..., None], np.inf, lab), axis=1)  # excluded pixels sort last
    middle = np.take_along_axis(ordered, np.maximum(keep - 1, 0)[:, None, None] // 2, axis=1)[:, 0]
    return np.where((keep >= 0.2 * w)[:, None], middle, everything).astype(np.float32)


def _nearest_background(lab: np.ndarray, background: np.ndarray, span: int) -> tuple[np.ndarray, np.ndarray]:
    """Distance (H, W) to the nearest row background within ``span`` rows, and that row (H, W)."""
    h = lab.shape[0]
    best = np.full(lab.shape[:2], np.inf, np.float32)
    row = np.zeros(lab.shape[:2], np.intp)
    planes = [np.ascontiguousarray(lab[..., c]) for c in range(3)]
    d2 = np.empty(lab.shape[:2], np.float32)
    tmp = np.empty_like(d2)
    for dy in range(-span, span + 1):
        rows = np.clip(np.arange(h) + dy, 0, h - 1)
        d2.fill(0)
        for c in range(3):
            np.subtract(planes[c], background[rows, c][:, None], out=tmp)
            d2 += tmp * tmp
        closer = d2 < best
        np.copyto(best, d2, where=closer)
        np.copyto(row, rows[:, None], where=closer)
    return np.sqrt(best), row


@dataclass(frozen=True)
class RowContrast:
    """How a landscape frame's pixels stand out from the background of their rows
    (:func:`row_contrast`), all at the working size.

    Attributes
    ----------
    lab : ndarray, shape (H, W, 3), float32
        The frame in CIELAB (L on 0–100, a* and b* centred on 0), after a 1 px blur.
    contrast : ndarray, shape (H, W), float32
        ΔE to the nearest background of the pixel's row or of the ``row_span_px`` rows
        around it.
    greener : ndarray, shape (H, W), float32
        How much lower the pixel's a* is than that background's (positive: greener).
    """

    lab: np.ndarray
    contrast: np.ndarray
    greener: np.ndarray


def row_contrast(frame: np.ndarray, cfg: VegetationConfig) -> RowContrast:
    """How a landscape frame's pixels stand out from the background of their rows.

    Parameters
    ----------
    frame : ndarray, shape (H, W, 3), uint8
        BGR, at the working size.
    cfg : VegetationConfig

    Returns
    -------
    RowContrast
    """
    lab = _lab(frame, 1.0)
    first, _ = _nearest_background(lab, _row_medians(lab, None), cfg.row_span_px)
    background = _row_medians(lab, first > max(cfg.contrast_min, _STANDS_OUT))  # again, without what stood out
    contrast, row = _nearest_background(lab, background, cfg.row_span_px)
    return RowContrast(lab, contrast, background[row, 1] - lab[..., 1])


#: The greenness factor of the confidence never falls below this (a crown grown into its
#: lower half can be less green on average than its background)
_GREEN_FLOOR = 0.05
#: The landscape confidence is the product of its factors to this power: the seed's
#: threshold of 0.35 then sits where the route's F1 peaks on the development campaign
#: (a product of 0.1); the ranking, and so mAP, does not change
_CONF_POWER = 0.45


def landscape_crowns(rc: RowContrast, cfg: VegetationConfig, *,
                     contrast_min: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Crown boxes and confidences from :func:`row_contrast`'s maps.

    The regions of :func:`landscape_regions`, scored by :func:`score_regions`.

    Parameters
    ----------
    rc : RowContrast
        :func:`row_contrast` of the frame, at the working size.
    cfg : VegetationConfig
        The landscape fields.
    contrast_min : float, optional
        Contrast a seed pixel needs, ΔE. Default ``cfg.contrast_min`` (the detector also
        passes each of ``cfg.contrast_steps``).

    Returns
    -------
    xyxy : ndarray, shape (n, 4), float32
        Boxes ``x1, y1, x2, y2`` at the working size, px (``x2``, ``y2`` exclusive).
    confidence : ndarray, shape (n,), float32
        In [0, 1].
    """
    return score_regions(*landscape_regions(rc, cfg, contrast_min=contrast_min), rc, cfg)


def landscape_regions(rc: RowContrast, cfg: VegetationConfig, *,
                      contrast_min: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Crown regions of a landscape frame: ``(labels, seeds)``, (H, W) int32 each, labelled
    ``1 … n`` (0: background).

    A crown's *seed* is a connected region (after closing) of pixels at least
    ``contrast_min`` (default ``cfg.contrast_min``) from their background and greener than
    it, of at least ``landscape_min_area_frac`` of the frame; its region is the seed grown
    by :func:`grow` (the seed itself when ``grow_colour_dist`` is 0).

    Parameters
    ----------
    rc : RowContrast
        :func:`row_contrast` of the frame, at the working size.
    cfg : VegetationConfig
        The landscape fields (``landscape_close_frac``, ``landscape_min_area_frac``, the
        ``grow_*`` ones).
    contrast_min : float, optional
        Contrast a seed pixel needs, ΔE (strictly more than this). Default ``cfg.contrast_min``.

    Returns
    -------
    labels : ndarray, shape (H, W), int32
        The grown regions, ``1 … n``; 0: background.
    seeds : ndarray, shape (H, W), int32
        The seeds, with the same labels.
    """
    w = rc.contrast.shape[1]
    mask = (rc.contrast > (cfg.contrast_min if contrast_min is None else contrast_min)) & (rc.greener > 0)
    k = _odd(w * cfg.landscape_close_frac)
    m = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)))
    seeds, big, xyxy, _ = regions(m, cfg.landscape_min_area_frac)
    lut = np.zeros(int(seeds.max()) + 1, np.int32)
    lut[big] = np.arange(1, len(big) + 1)
    seeds = lut[seeds]
    return (grow(seeds, xyxy, rc, cfg) if cfg.grow_colour_dist > 0 else seeds), seeds


def score_regions(labels: np.ndarray, seeds: np.ndarray, rc: RowContrast,
                  cfg: VegetationConfig) -> tuple[np.ndarray, np.ndarray]:
    """One box (n, 4) xyxy and confidence (n,) per labelled region of ``labels`` (H, W).

    The confidence is the region's fill and shape (as :func:`crowns`' boxes), times
    ``(mean contrast / contrast_full)³`` and ``mean greenness / green_full`` (each capped at
    1) over its ``seeds`` pixels (those that made it a crown, not those it grew by),
    ``sqrt(area / full_area_frac)`` below that area and ``edge_weight`` on the frame's
    edge, all to the power 0.45 (a product of 0.1 reads 0.35, the seed's threshold).

    Parameters
    ----------
    labels : ndarray, shape (H, W), int
        Regions labelled ``1 … n``, 0 elsewhere; a label without pixels gives no box.
    seeds : ndarray, shape (H, W), int
        Nonzero on the seed pixels (:func:`landscape_regions`).
    rc : RowContrast
        :func:`row_contrast` of the frame.
    cfg : VegetationConfig
        ``contrast_full``, ``green_full``, ``full_area_frac`` and ``edge_weight``.

    Returns
    -------
    xyxy : ndarray, shape (n, 4), float32
        One box per region present, in label order, px (``x2``, ``y2`` exclusive).
    confidence : ndarray, shape (n,), float32
        In [0, 1].
    """
    h, w = labels.shape
    n = int(labels.max()) + 1
    slices = ndimage.find_objects(labels)
    ids = np.array([i for i, sl in enumerate(slices, start=1) if sl is not None], np.intp)  # a grown region may be gone
    xyxy = np.array([[sx.start, sy.start, sx.stop, sy.stop] for sy, sx in (slices[i - 1] for i in ids)],
                    np.float32).reshape(-1, 4)
    area = np.bincount(labels.ravel(), minlength=n)[ids]
    seeded = np.where(seeds > 0, labels, 0).ravel()
    seed_area = np.maximum(np.bincount(seeded, minlength=n)[ids], 1)
    mean_c, mean_g = (np.bincount(seeded, weights=v.ravel(), minlength=n)[ids] / seed_area
                      for v in (rc.contrast, rc.greener))
    fill = area / np.maximum((xyxy[:, 2] - xyxy[:, 0]) * (xyxy[:, 3] - xyxy[:, 1]), 1)
    on_edge = (xyxy[:, 0] <= 0) | (xyxy[:, 1] <= 0) | (xyxy[:, 2] >= w) | (xyxy[:, 3] >= h)
    conf = (_confidence(xyxy, fill.astype(np.float32), w)
            * np.clip(mean_c / cfg.contrast_full, 0, 1) ** 3
            * np.clip(mean_g / cfg.green_full, _GREEN_FLOOR, 1)
            * np.sqrt(np.clip(area / (h * w * cfg.full_area_frac), 0, 1))
            * np.where(on_edge, cfg.edge_weight, 1.0)) ** _CONF_POWER
    return xyxy, conf.astype(np.float32)


#: colour_parts: a region's pixels are clustered on CIELAB and on position scaled so that
#: the region's longer side spans this many ΔE
_PART_SPAN = 40.0
#: … and a part is kept when it holds at least this share of the region
_PART_MIN_SHARE = 0.2
#: regions of fewer pixels are not split
_PART_MIN_PX = 60
#: k-means stops after this many rounds or when no centre moves by more than 0.5 ΔE
_KMEANS_STOP = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 10, 0.5)


def colour_parts(labels: np.ndarray, rc: RowContrast) -> np.ndarray:
    """Each region's two colour parts, as a label image (H, W) int32 (0: none).

    Crowns that overlap in the image join into one region however perfect the mask; but
    two trees seldom share a colour (distance haze, species, light). Each region's pixels
    are split in two by k-means on colour and position (the region's longer side scaled to
    40 ΔE), starting from its lighter and its darker half; each part's largest connected
    piece, where the part holds at least a fifth of the region, becomes a region of its own.
    Regions of fewer than 60 pixels are not split.

    Parameters
    ----------
    labels : ndarray, shape (H, W), int
        Regions labelled ``1 … n``, 0 elsewhere.
    rc : RowContrast
        :func:`row_contrast` of the frame (its ``lab`` colours).

    Returns
    -------
    ndarray, shape (H, W), int32
        The parts, labelled ``1 … k`` anew (k ≤ 2n), 0 elsewhere.
    """
    out = np.zeros(labels.shape, np.int32)
    n = 0
    for i, sl in enumerate(ndimage.find_objects(labels), start=1):
        if sl is None:
            continue
        own = labels[sl] == i
        ys, xs = np.nonzero(own)
        if len(ys) < _PART_MIN_PX:
            continue
        scale = _PART_SPAN / max(own.shape)
        points = np.column_stack([rc.lab[sl][own], xs * scale, ys * scale]).astype(np.float32)
        first = (points[:, 0] > np.median(points[:, 0])).astype(np.int32)  # lighter and darker half
        _, part, _ = cv2.kmeans(points, 2, first[:, None], _KMEANS_STOP, 1, cv2.KMEANS_USE_INITIAL_LABELS)
        part = part.ravel()
        for j in range(2):
            chosen = part == j
            if chosen.mean() < _PART_MIN_SHARE:
                continue
            piece = np.zeros(own.shape, np.uint8)
            piece[ys[chosen], xs[chosen]] = 1
            piece = cv2.morphologyEx(piece, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))  # rims of the other part
            count, pieces, stats, _ = cv2.connectedComponentsWithStats(piece, connectivity=8)
            if count < 2:
                continue
            largest = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
            n += 1
            out[sl][pieces == largest] = n
    return out


def grow(labels: np.ndarray, xyxy: np.ndarray, rc: RowContrast, cfg: VegetationConfig) -> np.ndarray:
    """Each region grown by the pixels around it that look like it rather than like their
    background.

    A pixel joins region ``i`` when it is within ``grow_colour_dist`` (ΔE) of the
    region's mean colour, nearer to that than to its row's background (``rc.contrast``),
    connected to the region through such pixels, and inside the region's box widened by
    half its width to each side, a fifth of its height above and ``grow_below`` heights
    below. Regions take pixels in order; a pixel belongs to the first that reaches it.

    Parameters
    ----------
    labels : ndarray, shape (H, W), int
        The regions labelled ``1 … n``, 0 elsewhere.
    xyxy : ndarray, shape (n, 4)
        Their boxes (px).
    rc : RowContrast
    cfg : VegetationConfig

    Returns
    -------
    ndarray, shape (H, W), int32
        The grown regions, labelled as ``labels``.
    """
    h, w = labels.shape
    out = np.zeros((h, w), np.int32)
    for n, (x1, y1, x2, y2) in enumerate(xyxy, start=1):
        bw, bh = x2 - x1, y2 - y1
        win = (slice(int(max(0, y1 - 0.2 * bh)), int(min(h, y2 + cfg.grow_below * bh))),
               slice(int(max(0, x1 - 0.5 * bw)), int(min(w, x2 + 0.5 * bw))))
        own = labels[win] == n
        lab = rc.lab[win]
        d2 = ((lab - lab[own].mean(axis=0)) ** 2).sum(axis=-1)
        alike = own | ((d2 < cfg.grow_colour_dist ** 2) & (d2 < rc.contrast[win] ** 2))
        count, parts = cv2.connectedComponents(alike.astype(np.uint8), connectivity=8)
        reached = np.zeros(count, bool)
        reached[parts[own]] = True
        mine = reached[parts]
        claimed = out[win]
        claimed[mine & (claimed == 0)] = n
    return out


def regions(mask: np.ndarray, min_area_frac: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The connected regions (8-connected) of a mask that cover at least ``min_area_frac`` of it.

    Parameters
    ----------
    mask : ndarray, shape (H, W), bool or uint8
        Nonzero where set.
    min_area_frac : float
        The smallest region, as a share of the mask's area H·W.

    Returns
    -------
    labels : ndarray, shape (H, W), int32
        The label image of every component (small ones too); 0: background.
    big : ndarray, shape (n,), int64
        The labels of the regions kept.
    xyxy : ndarray, shape (n, 4), float32
        Their boxes, px (``x2``, ``y2`` exclusive).
    fill : ndarray, shape (n,), float32
        Share of each box the region covers, in (0, 1].
    """
    _, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    big = np.nonzero(stats[1:, cv2.CC_STAT_AREA] >= min_area_frac * mask.size)[0] + 1
    xyxy = np.array([[x, y, x + bw, y + bh] for x, y, bw, bh in stats[big, :4]], np.float32).reshape(-1, 4)
    fill = stats[big, cv2.CC_STAT_AREA] / np.maximum((xyxy[:, 2] - xyxy[:, 0]) * (xyxy[:, 3] - xyxy[:, 1]), 1)
    return labels, big, xyxy, fill.astype(np.float32)


def _confidence(xyxy: np.ndarray, fill: np.ndarray, width: int) -> np.ndarray:
    """Foliage fill of the box, lowered for boxes flatter than 1:2 (0 at 1:5: hedges, strips
    of ground) or spanning the whole frame width."""
    wh = xyxy[:, 2:] - xyxy[:, :2]
    aspect = wh[:, 1] / np.maximum(wh[:, 0], 1)
    shape = np.clip((aspect - 0.2) / 0.3, 0, 1) * np.where(wh[:, 0] > 0.95 * width, 0.6, 1.0)
    return np.clip(np.sqrt(fill) * shape, 0, 1).astype(np.float32)


class VegetationDetector:
    """The ``vegetation`` backend: crowns without weights (see the module docstring).

    Parameters
    ----------
    cfg : DetectConfig
        ``vegetation`` holds the tuning; ``conf_threshold`` and ``iou_threshold`` apply as
        for the YOLO backends.
    """

    name = "vegetation"

    def __init__(self, cfg: DetectConfig | None = None) -> None:
        self.cfg = cfg or DetectConfig()

    def detect(self, frames: list[np.ndarray]) -> list[Detections]:
        """Boxes per frame; ``frames`` are (H, W, 3) uint8 BGR.

        Each frame is analysed at ``cfg.vegetation.work_width`` (never enlarged), by the landscape
        route where it has a level horizon and the close-up route otherwise, then NMS at
        ``cfg.iou_threshold``; boxes are scaled back to the frame and clipped to it.

        Parameters
        ----------
        frames : list of ndarray, shape (H, W, 3), uint8
            BGR frames; their sizes may differ.

        Returns
        -------
        list of Detections
            One per frame, in order: boxes in that frame's pixels, confidence above ``cfg.conf_threshold``, at most
            ``cfg.max_det`` boxes; no track ids.
        """
        return [self._detect_one(f) for f in frames]

    def _detect_one(self, frame: np.ndarray) -> Detections:
        v = self.cfg.vegetation
        h0, w0 = frame.shape[:2]
        scale = min(v.work_width / w0, 1.0)
        small = frame if scale == 1.0 else cv2.resize(frame, (round(w0 * scale), round(h0 * scale)),
                                                      interpolation=cv2.INTER_AREA)
        sky, horizon, green = _sky_and_horizon(small, v)
        if horizon is None:  # a close-up
            xyxy, fill = crowns(_foliage(small, sky, None, green, v), v)
            conf = _confidence(xyxy, fill, small.shape[1])
        else:
            xyxy, conf = self._landscape(small)
        keep = nms(xyxy, conf, iou_threshold=self.cfg.iou_threshold, score_threshold=self.cfg.conf_threshold,
                   max_det=self.cfg.max_det)
        # back to the frame's pixels, per axis (the work size is rounded), inside the frame
        to_frame = np.array([w0, h0, w0, h0], np.float64) / np.array([small.shape[1], small.shape[0]] * 2)
        boxes = np.clip(np.asarray(xyxy, np.float64).reshape(-1, 4)[keep] * to_frame, 0, [w0, h0, w0, h0])
        return Detections(boxes, conf[keep])

    def _landscape(self, small: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        v = self.cfg.vegetation
        rc = row_contrast(small, v)
        labels, seeds = landscape_regions(rc, v)
        found = [score_regions(labels, seeds, rc, v)]
        if v.colour_split_weight > 0:
            b, c = score_regions(colour_parts(labels, rc), seeds, rc, v)
            found.append((b, c * v.colour_split_weight))
        found += [(b, c * v.step_weight) for b, c in
                  (landscape_crowns(rc, v, contrast_min=t) for t in v.contrast_steps)]
        return np.concatenate([b for b, _ in found]), np.concatenate([c for _, c in found])
