"""Where the training-free detector loses its mAP, measured against the simulator's own masks.

Rebuilds the held-out campaign U (``sim_U.yaml``) scene by scene, renders each tree's alpha
alone for every exported frame and stacks them nearest-last into a label map of visible
trees, then scores boxes drawn from it with windcam's evaluator (docs/models.md, "Where the
rest is lost"):

- each tree's visible crown pixels, one box per tree (perfect instance segmentation);
- the union of those pixels (a perfect foliage mask), one box per connected region;
- the same mask through the close-up route's morphology (``vegetation.crowns``);
- the landscape route's regions (``landscape_crowns``) with every pixel outside a crown removed;
- those regions cut by tree: each region's pixels of each crown, one box each (a perfect
  split of touching and overlapping crowns, and no false pixels);
- the ``vegetation`` detector itself.

    python benchmarks/detector/vegetation_ceiling.py OUT/y_U     (run.sh's export; ~3 min)
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

import cv2
import numpy as np

from windcam.config import load_config
from windcam.detect import DetectConfig, open_detector
from windcam.detect import vegetation as veg
from windcam.detect.dataset import read_split
from windcam.detect.detections import Detections
from windcam.detect.metrics import detection_metrics
from windcam.sim.build import build_scene
from windcam.sim.config import SimConfig
from windcam.sim.run import campaign
from windcam.sim.scene import Scene, _crown_boxes, _draw_tree, _shift, project

HERE = Path(__file__).parent
WORK_WIDTH = 320


def tree_labels(scene: Scene, frames: Iterable[int] | None = None) -> Iterator[np.ndarray]:
    """Per frame of ``scene`` (or of ``frames``, indices): (H, W) int32, the index of the tree
    seen at each pixel (alpha over half; nearer trees cover farther ones, as ``render`` draws
    them), −1 elsewhere."""
    proj = project(scene)
    w, h, m = scene.width, scene.height, scene.margin
    buf = np.empty((h + 1, w + 1, 3), np.uint8)
    white = []
    for t in scene.trees:
        rgba = t.sprite.rgba.copy()
        rgba[..., :3] = 255
        white.append(dataclasses.replace(t, sprite=dataclasses.replace(t.sprite, rgba=rgba)))
    depth = np.array([t.depth_m for t in scene.trees])
    for i in range(scene.n_frames) if frames is None else frames:
        label = np.full((h, w), -1, np.int32)
        seen = np.flatnonzero(proj.visible[:, i])
        for k in seen[np.argsort(-proj.forward_m[seen, i] - 1e-6 * depth[seen])]:  # as render(): far first
            canvas = np.zeros((h + 2 * m, w + 2 * m, 3), np.uint8)
            t, sc = white[k], float(proj.scale[k, i])
            bx, by = t.sprite.base_xy
            _draw_tree(canvas, t, i, proj.u_px[k, i] - bx * sc + m, proj.base_y[k, i] - by * sc + m, sc)
            frame = _shift(canvas, scene.cam_px[i], m, (w, h), buf) if scene.cam_px is not None \
                else canvas[m:m + h, m:m + w]
            label[frame[..., 0] > 127] = k
        yield label


def crown_labels(cfg: SimConfig, every_s: float = 2.0) -> dict[tuple[str, int], np.ndarray]:
    """Per exported frame (video name, index): (H, W) int32, the visible tree's index where its
    crown box holds it, −1 elsewhere (trunks below the crown box, background)."""
    plans, syn, _ = campaign(cfg)
    out = {}
    for plan in plans:
        scene, spec = build_scene(cfg, plan, syn)
        boxes = _crown_boxes(scene, project(scene))
        h, w = scene.height, scene.width
        exported = range(0, scene.n_frames, max(round(every_s * scene.fps), 1))
        for i, label in zip(exported, tree_labels(scene, exported), strict=True):
            crown = np.full_like(label, -1)
            for k in np.unique(label[label >= 0]):
                x1, y1, x2, y2 = np.clip(np.round(boxes[k, i]), 0, [w, h, w, h]).astype(int)
                inside = label[y1:y2, x1:x2] == k
                crown[y1:y2, x1:x2][inside] = k
            out[(spec.video, i)] = crown
    return out


def region_boxes(mask: np.ndarray, min_area_frac: float = 0.001) -> Detections:
    """One box per connected region of a (H, W) bool mask, confidence its fill and shape."""
    _, _, xyxy, fill = veg.regions(mask, min_area_frac)
    return Detections(xyxy, veg._confidence(xyxy, fill, mask.shape[1]))


def instance_boxes(crown: np.ndarray) -> Detections:
    """One box per tree around its visible crown pixels, the larger the more confident."""
    ids = np.unique(crown[crown >= 0])
    xyxy, size = [], []
    for k in ids:
        ys, xs = np.nonzero(crown == k)
        xyxy.append([xs.min(), ys.min(), xs.max() + 1, ys.max() + 1])
        size.append(len(xs))
    return Detections(np.array(xyxy, np.float32).reshape(-1, 4), np.array(size, np.float32) / crown.size)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("export", type=Path, help="campaign U's YOLO export (run.sh: OUT/y_U)")
    args = ap.parse_args()
    data = args.export / "heldout.yaml"
    if not data.exists():  # run.sh writes it
        data.write_text("test: [images/train, images/val, images/test]\nnames:\n  0: tree\n")
    items = read_split(data, "test")
    labels = crown_labels(load_config(HERE / "sim_U.yaml", SimConfig))
    cfg = DetectConfig().vegetation
    frames, truths, crowns = [], [], []
    for it in items:
        img = cv2.imread(str(it.image))
        video, index = it.image.stem.rsplit("_", 1)
        frames.append(img)
        truths.append(it.boxes(img.shape[1], img.shape[0]))
        crowns.append(labels[(video + ".mp4", int(index))])
    scale = WORK_WIDTH / frames[0].shape[1]
    small_size = (WORK_WIDTH, round(frames[0].shape[0] * scale))
    small = [cv2.resize(f, small_size, interpolation=cv2.INTER_AREA) for f in frames]
    small_crowns = [cv2.resize(c, small_size, interpolation=cv2.INTER_NEAREST) for c in crowns]
    contrasts = [veg.row_contrast(f, cfg) for f in small]  # shared by the two landscape rows

    def at_work_size(boxes: Callable[[int], Detections]) -> list[Detections]:
        return [Detections(d.xyxy / scale, d.confidence) for d in map(boxes, range(len(small)))]

    def old_route(j: int) -> Detections:
        xyxy, fill = veg.crowns(small_crowns[j] >= 0, cfg, None)
        return Detections(xyxy, veg._confidence(xyxy, fill, WORK_WIDTH))

    def perfect_mask(j: int) -> Detections:
        return region_boxes(small_crowns[j] >= 0)

    def contrast_in_crowns(j: int) -> Detections:
        rc = dataclasses.replace(contrasts[j], contrast=np.where(small_crowns[j] >= 0, contrasts[j].contrast, 0))
        return Detections(*veg.landscape_crowns(rc, cfg))

    def regions_by_tree(j: int) -> Detections:
        labels, _ = veg.landscape_regions(contrasts[j], cfg)
        crown = small_crowns[j]
        piece = labels * (int(crown.max()) + 2) + crown + 1  # one id per (region, tree)
        return instance_boxes(np.where((labels > 0) & (crown >= 0), piece, -1))

    rows = [
        ("each tree's visible crown pixels, one box per tree", [instance_boxes(c) for c in crowns]),
        ("a perfect foliage mask, one box per connected region", at_work_size(perfect_mask)),
        ("the same mask through the close-up route's morphology", at_work_size(old_route)),
        ("the landscape route's regions with every pixel outside a crown removed", at_work_size(contrast_in_crowns)),
        ("those regions cut by tree (a perfect split, no false pixels)", at_work_size(regions_by_tree)),
        ("the vegetation detector", open_detector("vegetation", cfg=DetectConfig(conf_threshold=0.001)).detect(frames)),
    ]
    print(f"campaign U: {len(frames)} frames, {sum(len(t) for t in truths)} crowns")
    print("| what the boxes come from | mAP@50 |\n| --- | --- |")
    for name, preds in rows:
        print(f"| {name} | {detection_metrics(preds, truths)['map50']:.3f} |")


if __name__ == "__main__":
    main()
