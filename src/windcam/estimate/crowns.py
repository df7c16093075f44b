"""The crown map of a still camera: crowns found once, from evidence gathered over many frames.

A fixed camera's trees do not move, so the seed's per-segment rule (SORT over 20 frames,
detections at ≥ 0.35, tracks kept through 75 % of the segment) throws away what the rest of
the video knows: a crown the detector sees at 0.3 in every frame for a minute is a crown.
Here detections down to a low ``floor`` are gathered over a *window* of the video (~30 s,
cut where the view changes), linked over time by IoU with each crown's mean box
(:func:`cluster_detections`, SORT's :func:`~windcam.track.sort.associate`), and a crown is
kept where it is found in ``min_share`` of the window's surveyed frames. Every segment of
the window then reads those crowns, each in its median box.

**A crown's confidence** (what ``c_min`` compares and the fusion weighs) combines its
per-frame confidences ``c_k`` over the window's ``n`` surveyed frames (``c_k`` = 0 where it
was not found) as independent evidence, scaled to the share of frames a crown must fill::

    c = 1 − Π_k (1 − c_k) ^ (1 / (evidence_share · n))

A crown seen at confidence ``p`` in every frame reads ``1 − (1 − p)^(1/evidence_share)``
(``evidence_share`` 0.5: 0.35 → 0.58, 0.6 → 0.84); one seen in half the frames at ``p``
reads ``p``. The value does not grow with the window's length, only with how steadily and
how confidently the crown is seen (:func:`crown_confidence`).

Crowns can also be given (:func:`given_crowns`: boxes, a ``crowns.json`` or the MOT
detections of ``windcam detector run``); given boxes have confidence 1.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import cv2
import numpy as np

from windcam.detect.boxes import iou_matrix, nms
from windcam.detect.detections import Detections
from windcam.errors import ConfigError
from windcam.estimate.config import CrownMapConfig
from windcam.estimate.segments import TreeTrack
from windcam.track.sort import associate

__all__ = ["Crown", "CrownMap", "carry_ids", "check_crowns", "cluster_detections", "crown_confidence", "crown_map",
           "given_crowns", "parse_boxes", "thumbnail", "view_cuts", "window_bounds"]

#: Thumbnail size (w, h) for telling a change of view.
THUMB_WH = (32, 24)


@dataclass(frozen=True)
class Crown:
    """One crown of a map: its id, box (x1, y1, x2, y2; px of the frame), confidence in
    [0, 1], the share of surveyed frames it was found in, and where it came from
    (``detected``, ``given``)."""

    crown_id: int
    xyxy: tuple[float, float, float, float]
    confidence: float
    share: float = 1.0
    source: str = "detected"

    def to_dict(self) -> dict:
        """The crown as ``crowns.json`` writes it.

        Returns
        -------
        dict
            ``crown_id``, ``xyxy`` (px, to 0.1), ``confidence``, ``share``, ``source``.
        """
        return {"crown_id": self.crown_id, "xyxy": [round(float(v), 1) for v in self.xyxy],
                "confidence": round(self.confidence, 4), "share": round(self.share, 4), "source": self.source}


@dataclass(frozen=True)
class CrownMap:
    """The crowns of one window of a video: segments ``first_segment`` … ``last_segment``
    (inclusive), ``surveyed`` frames gathered, and whether the window reads its crowns from
    the map (``still``; a window whose detections move is read by per-segment SORT)."""

    crowns: tuple[Crown, ...]
    frame_wh: tuple[int, int]
    first_segment: int = 0
    last_segment: int = 2**31 - 1
    surveyed: int = 0
    still: bool = True
    held_share: float = 1.0  # share of the window's confident detections on its crowns

    def __len__(self) -> int:
        return len(self.crowns)

    def covers(self, segment: int) -> bool:
        """Whether the map's window holds segment number ``segment``.

        Parameters
        ----------
        segment : int
            A segment's index.

        Returns
        -------
        bool
        """
        return self.first_segment <= segment <= self.last_segment

    def tracks(self, n_frames: int) -> list[TreeTrack]:
        """Each crown as a track seen in all sampled frames of a segment, at its box and with
        its map confidence.

        Parameters
        ----------
        n_frames : int
            Sampled frames per segment.

        Returns
        -------
        list of TreeTrack
            One per crown, in the map's order.
        """
        frames = np.arange(n_frames)
        return [TreeTrack(c.crown_id, frames, np.repeat(np.asarray(c.xyxy, np.float64)[None], n_frames, axis=0),
                          np.full(n_frames, c.confidence)) for c in self.crowns]

    def to_dict(self, clip_s: float | None = None) -> dict:
        """The map as ``crowns.json`` writes it.

        Parameters
        ----------
        clip_s : float, optional
            The segment length, s; with it the window's ``t_start_s`` and ``t_end_s`` are added.

        Returns
        -------
        dict
        """
        out = {"first_segment": self.first_segment, "last_segment": self.last_segment, "surveyed": self.surveyed,
               "still": self.still, "held_share": round(self.held_share, 4),
               "crowns": [c.to_dict() for c in self.crowns]}
        if clip_s is not None:
            out = {"t_start_s": round(self.first_segment * clip_s, 4),
                   "t_end_s": round((self.last_segment + 1) * clip_s, 4), **out}
        return out


def crown_confidence(confidence: np.ndarray, *, evidence_share: float) -> float:
    """A crown's confidence from its per-frame confidences over a window's surveyed frames:
    ``1 − Π(1 − c_k)^(1 / (evidence_share · n))``.

    Parameters
    ----------
    confidence : ndarray, shape (n,), float
        The crown's detection confidence in each surveyed frame, 0 where it was not found.
    evidence_share : float
        Share of the frames whose evidence counts as one detection
        (:class:`~windcam.estimate.config.CrownMapConfig`'s ``evidence_share``).

    Returns
    -------
    float
        In [0, 1); 0 for no frame.
    """
    c = np.clip(np.asarray(confidence, np.float64), 0.0, 1.0 - 1e-9)
    if c.size == 0:
        return 0.0
    return float(-math.expm1(np.log1p(-c).sum() / (evidence_share * c.size)))


def cluster_detections(dets: Sequence[Detections], *, match_iou: float
                       ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Detections of consecutive frames linked into crowns: a detection joins the crown whose
    mean box it overlaps most (IoU ≥ ``match_iou``, one detection per crown and frame, the
    Hungarian method where needed); the others start crowns.

    Parameters
    ----------
    dets : sequence of Detections
        One per surveyed frame, in order.
    match_iou : float
        The least IoU with a crown's mean box that joins it.

    Returns
    -------
    list of (frames, boxes, confidences)
        Per crown, in order of first appearance: frame indices (k,) int, boxes (k, 4)
        float64 px and confidences (k,) float.
    """
    frames: list[list[int]] = []
    boxes: list[list[np.ndarray]] = []
    confs: list[list[float]] = []
    sums = np.zeros((0, 4))
    for k, d in enumerate(dets):
        xyxy = d.xyxy.astype(np.float64)
        counts = np.array([len(f) for f in frames], np.float64).reshape(-1, 1)
        matches, new, _ = associate(xyxy, sums / np.maximum(counts, 1), match_iou)
        for i, j in matches:
            frames[j].append(k)
            boxes[j].append(xyxy[i])
            confs[j].append(float(d.confidence[i]))
        for i in new:
            frames.append([k])
            boxes.append([xyxy[i]])
            confs.append([float(d.confidence[i])])
        sums = np.array([np.sum(b, axis=0) for b in boxes]).reshape(-1, 4)
    return [(np.array(f), np.array(b), np.array(c)) for f, b, c in zip(frames, boxes, confs, strict=True)]


def crown_map(dets: Sequence[Detections], *, frame_wh: tuple[int, int], cfg: CrownMapConfig, nms_iou: float,
              conf_threshold: float, first_segment: int = 0, last_segment: int = 2**31 - 1) -> CrownMap:
    """The crowns of one window from its surveyed frames' detections.

    A crown found in at least ``cfg.min_share`` of the frames is kept, in its median box,
    with :func:`crown_confidence`; crowns overlapping a more confident one by more than
    ``nms_iou`` are dropped (the detector's alternative boxes for the same tree). The map
    is ``still`` when its crowns hold ``cfg.still_share`` of the detections at or above
    ``conf_threshold`` (a moving camera's crowns cross the frame and join no crown for long).
    Ids run 1… from left to right.

    Parameters
    ----------
    dets : sequence of Detections
        One per surveyed frame, down to the survey's floor.
    frame_wh : tuple of 2 int
        The frame's width and height, px.
    cfg : CrownMapConfig
        The map's settings.
    nms_iou : float
        Crowns overlapping a more confident one by more are dropped.
    conf_threshold : float
        The detector's operating confidence, for the ``still`` test.
    first_segment, last_segment : int, optional
        The window's segments (inclusive).

    Returns
    -------
    CrownMap
    """
    n = len(dets)
    kept_boxes, kept_conf, kept_share = [], [], []
    for frames, boxes, confs in cluster_detections(dets, match_iou=cfg.match_iou):
        share = len(frames) / max(n, 1)
        if share < cfg.min_share:
            continue
        per_frame = np.zeros(n)
        per_frame[frames] = confs
        kept_boxes.append(np.median(boxes, axis=0))
        kept_conf.append(crown_confidence(per_frame, evidence_share=cfg.evidence_share))
        kept_share.append(share)
    xyxy = np.array(kept_boxes, np.float64).reshape(-1, 4)
    found = (nms(xyxy, np.array(kept_conf), iou_threshold=nms_iou, score_threshold=0.0) if len(xyxy)
             else np.zeros(0, np.int64))
    keep = sorted(found.tolist(), key=lambda i: (xyxy[i, 0] + xyxy[i, 2], xyxy[i, 1]))
    crowns = tuple(Crown(k + 1, tuple(float(v) for v in xyxy[i]), kept_conf[i], kept_share[i])  # type: ignore[arg-type]
                   for k, i in enumerate(keep))
    held = _held_share(dets, xyxy[keep] if len(keep) else np.zeros((0, 4)), conf_threshold, cfg.match_iou)
    return CrownMap(crowns, frame_wh, first_segment, last_segment, n, bool(crowns) and held >= cfg.still_share,
                    held)


def _held_share(dets: Sequence[Detections], crowns_xyxy: np.ndarray, conf_threshold: float,
                match_iou: float) -> float:
    """Share of the detections at or above ``conf_threshold`` that overlap a crown by ``match_iou``."""
    confident = [d.xyxy[d.confidence >= conf_threshold].astype(np.float64) for d in dets]
    total = sum(len(b) for b in confident)
    if total == 0:
        return 1.0 if len(crowns_xyxy) else 0.0
    if len(crowns_xyxy) == 0:
        return 0.0
    held = sum(int((iou_matrix(b, crowns_xyxy).max(axis=1) >= match_iou).sum()) for b in confident if len(b))
    return held / total


def carry_ids(previous: CrownMap | None, current: CrownMap, *, match_iou: float, next_id: int) -> CrownMap:
    """A map with the ids of the previous window's crowns it overlaps, so a tree keeps its id
    from window to window.

    Parameters
    ----------
    previous : CrownMap or None
        The last window's map with crowns (None for the first window: ids are kept).
    current : CrownMap
        This window's map.
    match_iou : float
        The least IoU that carries an id over.
    next_id : int
        The first id for crowns new in this window.

    Returns
    -------
    CrownMap
        ``current`` with its crowns renumbered.
    """
    if previous is None or not len(previous) or not len(current):
        ids = list(range(next_id, next_id + len(current))) if previous is not None else [c.crown_id for c in
                                                                                          current.crowns]
    else:
        a = np.array([c.xyxy for c in current.crowns], np.float64)
        b = np.array([c.xyxy for c in previous.crowns], np.float64)
        matches, _, _ = associate(a, b, match_iou)
        found = {int(i): previous.crowns[int(j)].crown_id for i, j in matches}
        ids, nxt = [], next_id
        for i in range(len(current)):
            if i in found:
                ids.append(found[i])
            else:
                ids.append(nxt)
                nxt += 1
    return replace(current, crowns=tuple(replace(c, crown_id=i) for c, i in zip(current.crowns, ids, strict=True)))


def thumbnail(grey: np.ndarray) -> np.ndarray:
    """A frame's luma as a small thumbnail, for :func:`view_cuts`.

    Parameters
    ----------
    grey : ndarray, shape (H, W), uint8
        The frame's luma.

    Returns
    -------
    ndarray, shape (24, 32), float32
    """
    return cv2.resize(grey, THUMB_WH, interpolation=cv2.INTER_AREA).astype(np.float32)


def view_cuts(thumbs: Sequence[np.ndarray], *, min_corr: float) -> np.ndarray:
    """Where the view changes between consecutive thumbnails: their Pearson correlation is
    below ``min_corr`` (a flat thumbnail correlates with nothing, so two flat ones in a row —
    a covered lens — are no change).

    Parameters
    ----------
    thumbs : sequence of ndarray, each shape (24, 32)
        Thumbnails (:func:`thumbnail`) in order.
    min_corr : float
        The least correlation of the same view.

    Returns
    -------
    ndarray, shape (n - 1,), bool
        True at k where the view changes between thumbnails k and k + 1.
    """
    if len(thumbs) < 2:
        return np.zeros(0, bool)
    flat = np.stack([t.ravel() for t in thumbs]).astype(np.float64)
    flat -= flat.mean(axis=1, keepdims=True)
    norm = np.linalg.norm(flat, axis=1)
    valid = norm > 1e-6 * flat.shape[1]
    unit = flat / np.where(valid, norm, 1.0)[:, None]
    corr = (unit[:-1] * unit[1:]).sum(axis=1)
    return (corr < min_corr) & valid[:-1] & valid[1:]


def window_bounds(n_segments: int, *, per_window: int, cut_after: Sequence[int] = ()) -> list[tuple[int, int]]:
    """Segments 0 … n − 1 as windows of about ``per_window`` segments, a new one after each
    segment in ``cut_after``; a stretch between cuts is split into equal windows of about
    ``per_window`` (at least one).

    Parameters
    ----------
    n_segments : int
        Segments in the video.
    per_window : int
        Segments per window, about.
    cut_after : sequence of int, optional
        Segments after which the view changes.

    Returns
    -------
    list of (first, last)
        Each window's first and last segment, inclusive.
    """
    bounds: list[tuple[int, int]] = []
    starts = [0] + sorted({c + 1 for c in cut_after if 0 <= c < n_segments - 1})
    ends = [s - 1 for s in starts[1:]] + [n_segments - 1]
    for lo, hi in zip(starts, ends, strict=True):
        length = hi - lo + 1
        parts = max(1, round(length / max(per_window, 1)))
        edges = np.linspace(lo, hi + 1, parts + 1).round().astype(int)
        bounds.extend((int(a), int(b) - 1) for a, b in zip(edges[:-1], edges[1:], strict=True) if b > a)
    return bounds


def _bad(message: str) -> ConfigError:
    """A problem with the given crowns (the CLI names its flag)."""
    return ConfigError(message, settings=("crowns",))


def parse_boxes(text: str) -> list[tuple[float, float, float, float]]:
    """Boxes given as text.

    Parameters
    ----------
    text : str
        ``x1,y1,x2,y2[;x1,y1,x2,y2…]``, px.

    Returns
    -------
    list of (x1, y1, x2, y2)
        Floats, px.

    Raises
    ------
    ConfigError
        Where a part is not four finite numbers with x2 > x1 and y2 > y1, or no box is given.
    """
    boxes = []
    for part in (p.strip() for p in text.split(";")):
        if not part:
            continue
        try:
            values = [float(v) for v in part.split(",")]
        except ValueError:
            values = []
        if len(values) != 4 or not all(math.isfinite(v) for v in values):
            raise _bad(f"crown {part!r} is not a box (crowns): expected x1,y1,x2,y2 in pixels (several "
                       "separated by ';'), or a crowns.json / detections.txt file")
        x1, y1, x2, y2 = values
        if x2 <= x1 or y2 <= y1:
            raise _bad(f"crown box {part!r} needs x2 > x1 and y2 > y1 (crowns)")
        boxes.append((x1, y1, x2, y2))
    if not boxes:
        raise _bad(f"crowns {text!r}: no box given (crowns)")
    return boxes


def check_crowns(spec: str | Path) -> None:
    """The checks of :func:`given_crowns` that need no frame: the boxes parse, or the file
    exists and reads as a ``crowns.json`` or MOT detections (``watch`` runs them before it
    opens anything).

    Parameters
    ----------
    spec : str or Path
        As for :func:`given_crowns`.

    Raises
    ------
    ConfigError
    """
    path = Path(str(spec))
    if path.suffix.lower() in (".json", ".txt", ".csv") or path.is_file():
        if not path.is_file():
            raise _bad(f"crowns file {path} does not exist (crowns)")
        if path.suffix.lower() == ".json":
            _json_boxes(path)
        else:
            _mot_rows(path)
    else:
        parse_boxes(str(spec))


def given_crowns(spec: str | Path, *, frame_wh: tuple[int, int], cfg: CrownMapConfig, nms_iou: float,
                 conf_threshold: float, min_crown_px: float = 0.0) -> CrownMap:
    """The user's crowns for a whole video: boxes ``x1,y1,x2,y2[;…]``, a ``crowns.json``
    written by ``windcam estimate`` (its ``crowns``), or the MOT ``detections.txt`` of
    ``windcam detector run`` (voted into a map as detections are, :func:`crown_map`).
    A box must lie inside the frame and be at least ``min_crown_px`` on its smaller side;
    anything else is an error (a clipped or tiny box would be read as a storm).

    Parameters
    ----------
    spec : str or Path
        The boxes as text, or a ``.json`` / ``.txt`` / ``.csv`` file.
    frame_wh : tuple of 2 int
        The frame's width and height, px.
    cfg : CrownMapConfig
        The map's settings (for a detections file).
    nms_iou, conf_threshold : float
        As for :func:`crown_map` (for a detections file).
    min_crown_px : float, optional
        The smallest box side the reader reads, px
        (:class:`~windcam.estimate.config.EstimateConfig`'s ``min_crown_px``). Default 0.

    Returns
    -------
    CrownMap
        Given boxes have confidence 1 and source ``given``.

    Raises
    ------
    ConfigError
        Where the file is missing or unreadable, or a box is not one or lies outside the frame.
    """
    path = Path(str(spec))
    if path.suffix.lower() in (".json", ".txt", ".csv") or path.is_file():
        if not path.is_file():
            raise _bad(f"crowns file {path} does not exist (crowns)")
        if path.suffix.lower() == ".json":
            boxes = _json_boxes(path)
        else:
            return _mot_map(path, frame_wh=frame_wh, cfg=cfg, nms_iou=nms_iou, conf_threshold=conf_threshold)
    else:
        boxes = parse_boxes(str(spec))
    w, h = frame_wh
    crowns = []
    for k, (x1, y1, x2, y2) in enumerate(boxes, 1):
        text = f"crown box {x1:g},{y1:g},{x2:g},{y2:g}"
        inside = (max(0.0, x1), max(0.0, y1), min(float(w), x2), min(float(h), y2))
        if inside[2] - inside[0] <= 0 or inside[3] - inside[1] <= 0:
            raise _bad(f"{text} lies outside the {w}×{h} frame (crowns)")
        if inside != (x1, y1, x2, y2):
            raise _bad(f"{text} reaches outside the {w}×{h} frame (crowns): give a box inside it "
                       f"(0 <= x1 < x2 <= {w}, 0 <= y1 < y2 <= {h}), e.g. {','.join(f'{v:g}' for v in inside)}")
        side = min(x2 - x1, y2 - y1)
        if side < min_crown_px:
            raise _bad(f"{text} is {x2 - x1:g}×{y2 - y1:g} px; the motion reader needs a crown at least "
                       f"{min_crown_px:g} px on its smaller side (min_crown_px): draw the box round the whole crown")
        crowns.append(Crown(k, inside, 1.0, 1.0, "given"))
    return CrownMap(tuple(crowns), frame_wh)


def _json_boxes(path: Path) -> list[tuple[float, float, float, float]]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        boxes = [tuple(float(v) for v in c["xyxy"]) for c in data["crowns"]]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise _bad(f"{path} (crowns): expected a crowns.json of windcam estimate, with "
                          f"'crowns': [{{'xyxy': [x1, y1, x2, y2]}}, …] ({exc})") from None
    bad = [b for b in boxes if len(b) != 4 or b[2] <= b[0] or b[3] <= b[1]]
    if bad or not boxes:
        raise _bad(f"{path} (crowns): {'no crown' if not boxes else f'box {bad[0]} is not x1,y1,x2,y2'}")
    return boxes  # type: ignore[return-value]


def _mot_rows(path: Path) -> np.ndarray:
    from windcam.track.mot import read_mot

    try:
        return read_mot(path)
    except Exception as exc:  # TrackError: the same message, as a config problem of --crowns
        raise _bad(f"{exc} (crowns)") from None


def _mot_map(path: Path, *, frame_wh: tuple[int, int], cfg: CrownMapConfig, nms_iou: float,
             conf_threshold: float) -> CrownMap:
    from windcam.track.mot import iter_frames

    rows = _mot_rows(path)
    present = np.unique(rows[:, 0].astype(int))
    step = int(np.gcd.reduce(np.diff(present))) if len(present) > 1 else 1  # detector run --every N
    try:
        dets = [Detections(xyxy, conf) for f, xyxy, conf in iter_frames(rows) if (f - present[0]) % step == 0
                and f >= present[0]]
    except ValueError as exc:  # NaN or negative sizes
        raise _bad(f"{path} (crowns): {exc}") from None
    found = crown_map(dets, frame_wh=frame_wh, cfg=cfg, nms_iou=nms_iou, conf_threshold=conf_threshold)
    if not len(found):
        raise _bad(f"{path} (crowns): no crown is found in {cfg.min_share:.0%} of its {len(dets)} frames")
    return replace(found, crowns=tuple(replace(c, source="given") for c in found.crowns), still=True)
