import shutil
import zipfile

import cv2
import numpy as np
import pytest
import yaml

from tests.conftest import DATA, fixture_path
from windcam.detect.cvat import import_cvat, source_key
from windcam.detect.dataset import read_split
from windcam.errors import DetectorError

EXPORT = DATA / "cvat" / "yolo11"


def _zip(folder, path):
    with zipfile.ZipFile(path, "w") as zf:
        for p in sorted(folder.rglob("*")):
            zf.write(p, p.relative_to(folder))
    return path


@pytest.mark.parametrize("as_zip", [False, True])
def test_import_keeps_trees_and_splits_by_video_and_day(tmp_path, as_zip):
    src = fixture_path(EXPORT)
    if as_zip:
        src = _zip(src, tmp_path / "export.zip")
    data = import_cvat(src, tmp_path / "ds")
    spec = yaml.safe_load(data.read_text())
    assert spec["names"] == {0: "tree"} and spec["train"] == "images/train" and spec["val"] == "images/val"
    train, val = read_split(data, "train"), read_split(data, "val")
    assert len(train) + len(val) == 7
    # six (day, video) groups: 85/15 puts the chronologically last one in val
    assert [p.image.name for p in val] == ["20240319T080000.000Z_cam1.jpg"]
    first = next(p for p in train if p.image.stem == "20240315T110138.250Z_cam1")
    # the person box (class 0 in CVAT) is dropped, the tree box kept: 0.5±0.15 of 64 px wide
    assert first.xyxy.shape == (1, 4)
    assert first.xyxy[0].tolist() == pytest.approx([22.4, 5.4, 41.6, 23.4], abs=1e-3)
    empty = next(p for p in train if p.image.stem == "20240316T090000.000Z_cam1")
    assert empty.xyxy.shape == (0, 4)
    # both frames of cam1 on 2024-03-15 (near duplicates) sit in the same split
    assert {source_key(p.image) for p in train} >= {"2024-03-15|cam1", "2024-03-15|cam2"}


def test_import_without_images_uses_the_frames_folder(tmp_path):
    labels_only = tmp_path / "export"
    shutil.copytree(fixture_path(EXPORT), labels_only)
    frames = tmp_path / "frames"
    frames.mkdir()
    for jpg in (labels_only / "obj_train_data").glob("*.jpg"):
        jpg.rename(frames / jpg.name)
    with pytest.raises(DetectorError, match=r"no image in the export.*\(images_dir\)"):
        import_cvat(labels_only, tmp_path / "ds1")
    data = import_cvat(labels_only, tmp_path / "ds2", images_dir=frames)
    assert len(read_split(data, "train")) == 6


def test_import_refuses_bad_exports(tmp_path):
    bad = tmp_path / "bad"
    shutil.copytree(fixture_path(EXPORT), bad)
    (bad / "obj.names").write_text("car\nperson\n")
    with pytest.raises(DetectorError, match="none is 'tree'"):
        import_cvat(bad, tmp_path / "o1")
    (bad / "obj.names").write_text("tree\n")
    (bad / "obj_train_data" / "20240319T080000.000Z_cam1.txt").write_text("0 0.5 0.5 1.7 0.2\n")
    with pytest.raises(DetectorError, match=r"20240319T080000.000Z_cam1.txt:1: expected"):
        import_cvat(bad, tmp_path / "o2")
    evil = tmp_path / "evil.zip"
    with zipfile.ZipFile(evil, "w") as zf:
        zf.writestr("../outside.txt", "0 0.5 0.5 0.1 0.1\n")
    with pytest.raises(DetectorError, match="outside the folder"):
        import_cvat(evil, tmp_path / "o3")
    assert not (tmp_path / "outside.txt").exists()


def test_source_key_from_names_and_sidecars(tmp_path):
    assert source_key(tmp_path / "20240315T110138.250Z_cam 1.jpg") == "2024-03-15|cam 1"
    img = tmp_path / "frame_0001.jpg"
    img.write_bytes(b"")
    assert source_key(img) == "9999-99-99|frame_0001"
    img.with_suffix(".json").write_text('{"time_utc": "2024-05-01T10:00:00Z", "video": "/v/cam9.mp4"}')
    assert source_key(img) == "2024-05-01|cam9"


def test_read_split_of_a_relative_data_yaml_without_path(tmp_path, monkeypatch):
    """A data.yaml named by a relative path, with no ``path`` key: splits are relative to
    its folder (this once looked in ``folder/folder/images``)."""
    (tmp_path / "ds" / "images" / "test").mkdir(parents=True)
    (tmp_path / "ds" / "labels" / "test").mkdir(parents=True)
    cv2.imwrite(str(tmp_path / "ds" / "images" / "test" / "a.jpg"), np.zeros((8, 8, 3), np.uint8))
    (tmp_path / "ds" / "labels" / "test" / "a.txt").write_text("0 0.5 0.5 0.25 0.5\n")
    (tmp_path / "ds" / "heldout.yaml").write_text("test: [images/test]\nnames:\n  0: tree\n")
    monkeypatch.chdir(tmp_path)
    (image,) = read_split("ds/heldout.yaml", "test")
    assert image.image.name == "a.jpg"
    assert image.normalized.tolist() == [[0.5, 0.5, 0.25, 0.5]]
