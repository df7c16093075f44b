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
   background; closing, connected components, one box each (:func:`landscape_crowns`);
3. confidence from the box's fill and shape, its mean contrast and greenness; crowns found
   at the higher ``contrast_steps`` are offered too, at ``step_weight`` of theirs (touching
   crowns part where the contrast between them dips).

*Close-up* (no level horizon: a crown filling the frame, sky behind it):

1. *foliage*: excess green ``2g − r − b`` of the chromaticities above ``exg_min`` (leaves,
   green or yellowing), or far in colour from the sky in its row (pale or sunlit crowns);
2. opening (drops trunks and twigs), closing (joins a crown's leaves), connected
   components, and a distance-transform watershed that splits touching crowns
   (:func:`crowns`);
3. confidence from the share of foliage inside the box and the box's shape.
"""

from __future__ import annotations

import cv2
import numpy as np

from windcam.detect.boxes import nms
from windcam.detect.config import DetectConfig, VegetationConfig
from windcam.detect.detections import Detections

__all__ = ["VegetationDetector", "crowns", "foliage_mask", "landscape_crowns", "regions", "row_contrast"]


def _odd(n: float) -> int:
    return max(int(n) | 1, 1)


def foliage_mask(frame: np.ndarray, cfg: VegetationConfig) -> tuple[np.ndarray, np.ndarray | None]:
    """Crown-candidate pixels of a (H, W, 3) uint8 BGR frame, sky and ground removed.

    Returns
    -------
    mask : ndarray, shape (H, W), bool
    horizon : ndarray, shape (W,), or None
        The horizon row of each column, where the frame has a level one.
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
    """Crown boxes (n, 4) xyxy and their foliage fill (n,) from a foliage mask (H, W) bool.

    With a ``horizon`` (W,), a component must reach up to it (patches of the ground are
    not crowns); slivers under 4 % of the frame height are dropped. Each crown's box leaves
    out its trunk: rows below the widest one and narrower than a quarter of it.
    """
    h, w = mask.shape
    m = mask.astype(np.uint8)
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
    dist = cv2.distanceTransform(comp, cv2.DIST_L2, 5)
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


def row_contrast(frame: np.ndarray, cfg: VegetationConfig) -> tuple[np.ndarray, np.ndarray]:
    """How a landscape frame's pixels stand out from the background of their rows.

    Parameters
    ----------
    frame : ndarray, shape (H, W, 3), uint8
        BGR, at the working size.
    cfg : VegetationConfig

    Returns
    -------
    contrast : ndarray, shape (H, W), float32
        CIELAB distance (ΔE, L on 0–100) to the nearest background of the pixel's row or of
        the ``row_span_px`` rows around it.
    greener : ndarray, shape (H, W), float32
        How much lower the pixel's a* is than that background's (positive: greener).
    """
    lab = _lab(frame, 1.0)
    first, _ = _nearest_background(lab, _row_medians(lab, None), cfg.row_span_px)
    background = _row_medians(lab, first > max(cfg.contrast_min, _STANDS_OUT))  # again, without what stood out
    contrast, row = _nearest_background(lab, background, cfg.row_span_px)
    return contrast, background[row, 1] - lab[..., 1]


def landscape_crowns(contrast: np.ndarray, greener: np.ndarray, cfg: VegetationConfig, *,
                     contrast_min: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Crown boxes (n, 4) xyxy and confidences (n,) from :func:`row_contrast`'s maps.

    A crown is a connected region (after closing) of pixels at least ``contrast_min``
    (default ``cfg.contrast_min``) from their background and greener than it, of at least
    ``landscape_min_area_frac`` of the frame. Its confidence is its fill and shape
    (as :func:`crowns`' boxes), times ``(mean contrast / contrast_full)³`` and
    ``mean greenness / green_full``, each capped at 1.
    """
    w = contrast.shape[1]
    mask = ((contrast > (cfg.contrast_min if contrast_min is None else contrast_min)) & (greener > 0))
    k = _odd(w * cfg.landscape_close_frac)
    m = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_CLOSE, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)))
    labels, big, xyxy, fill = regions(m, cfg.landscape_min_area_frac)
    n = int(labels.max()) + 1
    area = np.bincount(labels.ravel(), minlength=n)[big]
    mean_c, mean_g = (np.bincount(labels.ravel(), weights=v.ravel(), minlength=n)[big] / area
                      for v in (contrast, greener))
    conf = _confidence(xyxy, fill, w) * np.clip(mean_c / cfg.contrast_full, 0, 1) ** 3 \
        * np.clip(mean_g / cfg.green_full, 0, 1)
    return xyxy, conf.astype(np.float32)


def regions(mask: np.ndarray, min_area_frac: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The connected regions (8-connected) of a (H, W) mask covering at least
    ``min_area_frac`` of it: the label image (H, W), their labels (n,), boxes (n, 4) xyxy
    and fills (n,) (share of the box the region covers)."""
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
        """Boxes per frame; ``frames`` are (H, W, 3) uint8 BGR."""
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
        return Detections(xyxy[keep] / scale, conf[keep])

    def _landscape(self, small: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        v = self.cfg.vegetation
        contrast, greener = row_contrast(small, v)
        found = [landscape_crowns(contrast, greener, v)]
        found += [(b, c * v.step_weight) for b, c in
                  (landscape_crowns(contrast, greener, v, contrast_min=t) for t in v.contrast_steps)]
        return np.concatenate([b for b, _ in found]), np.concatenate([c for _, c in found])
