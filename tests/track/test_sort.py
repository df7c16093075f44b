import numpy as np
import pytest

from tests.conftest import MOT15, fixture_path
from windcam.detect import Detections
from windcam.track import KalmanBoxTrack, Sort, associate, track_file
from windcam.track.sort import xyxy_to_z, z_to_xyxy

REFERENCE = ["TUD-Campus", "KITTI-17", "ETH-Sunnyday"]
ALL = ["ADL-Rundle-6", "ADL-Rundle-8", "ETH-Bahnhof", "ETH-Pedcross2", "ETH-Sunnyday", "KITTI-13", "KITTI-17",
       "PETS09-S2L1", "TUD-Campus", "TUD-Stadtmitte", "Venice-2"]


def _rows(path):
    out = {}
    for line in path.read_text().splitlines():
        f, i, *box = line.split(",")[:6]
        out.setdefault(int(f), []).append((int(i), tuple(box)))  # box kept as printed, 2 decimals
    return out


@pytest.mark.parametrize("seq", REFERENCE)
def test_reproduces_the_reference_sort(seq, tmp_path):
    ours = tmp_path / "out.txt"
    track_file(fixture_path(MOT15 / seq / "det.txt"), ours)
    got, want = _rows(ours), _rows(fixture_path(MOT15 / seq / "sort_reference.txt"))
    assert got.keys() == want.keys()
    relabel: dict[int, int] = {}
    for frame, rows in want.items():
        assert sorted(b for _, b in got[frame]) == sorted(b for _, b in rows), f"frame {frame}"
        by_box = {b: i for i, b in got[frame]}
        for i, b in rows:
            assert relabel.setdefault(by_box[b], i) == i  # one-to-one relabelling
    assert len(set(relabel.values())) == len(relabel)


@pytest.mark.parametrize("seq", ALL)
def test_every_mot15_sequence_runs(seq, tmp_path):
    det = fixture_path(MOT15 / seq / "det.txt")
    n = track_file(det, tmp_path / "t.txt")
    n_det = len(det.read_text().splitlines())
    assert 0 < n <= n_det


def test_z_round_trip():
    box = np.array([10.0, 20.0, 50.0, 100.0])
    z = xyxy_to_z(box)
    assert z.tolist() == [30.0, 60.0, 3200.0, 0.5]
    assert z_to_xyxy(z) == pytest.approx(box)


def test_kalman_learns_a_constant_velocity():
    track = KalmanBoxTrack(np.array([0.0, 0, 20, 40]), 1)
    for k in range(1, 30):
        track.predict()
        track.update(np.array([5.0 * k, 0, 5.0 * k + 20, 40]))
    ahead = track.predict()
    assert ahead == pytest.approx([150.0, 0, 170, 40], abs=0.5)  # 5 px/frame, learned
    p_before = np.trace(track.P)
    track.update(np.array([150.0, 0, 170, 40]))
    assert np.trace(track.P) < p_before


def test_associate_one_to_one_conflict_and_threshold():
    tracks = np.array([[0, 0, 10, 10], [20, 0, 30, 10]], float)
    dets = np.array([[21, 0, 31, 10], [1, 0, 11, 10]], float)
    m, ud, ut = associate(dets, tracks)
    assert sorted(map(tuple, m)) == [(0, 1), (1, 0)] and len(ud) == 0 and len(ut) == 0
    # two detections want track 0: the Hungarian method gives it the better one
    dets = np.array([[2, 0, 12, 10], [0, 0, 10, 10], [100, 100, 110, 110]], float)
    m, ud, ut = associate(dets, tracks[:1])
    assert m.tolist() == [[1, 0]] and ud.tolist() == [0, 2] and len(ut) == 0
    # a pair below the threshold is no match
    m, ud, ut = associate(np.array([[8, 0, 18, 10]], float), tracks[:1], iou_threshold=0.3)
    assert len(m) == 0 and ud.tolist() == [0] and ut.tolist() == [0]
    m, ud, ut = associate(np.zeros((0, 4)), tracks)
    assert len(m) == 0 and ut.tolist() == [0, 1]


def test_tracks_report_after_min_hits_and_end_after_max_age():
    tracker = Sort(max_age=1, min_hits=3)
    box = Detections([[0, 0, 20, 40]], [0.8])
    shown = [len(tracker.update(box)) for _ in range(5)]
    assert shown == [1, 1, 1, 1, 1]  # the first min_hits frames report everything
    late = Sort(max_age=1, min_hits=3)
    for _ in range(4):
        late.update(Detections.empty())
    # a new track has no hits yet: matched on three more frames, it is shown on the third
    assert [len(late.update(box)) for _ in range(4)] == [0, 0, 0, 1]
    out = late.update(box)
    assert out.track_id.tolist() == [1] and out.confidence.tolist() == pytest.approx([0.8])
    late.update(Detections.empty())
    assert len(late.tracks) == 1  # unseen for one frame: kept (max_age 1)
    late.update(Detections.empty())
    assert len(late.tracks) == 0
    # ids are per tracker instance
    assert Sort().update(box).track_id.tolist() == [1]


def test_track_cli(tmp_path):
    from windcam.cli import main

    out = tmp_path / "tracks.txt"
    det = fixture_path(MOT15 / "TUD-Campus" / "det.txt")
    assert main(["track", str(det), "--out", str(out), "--min-hits", "1"]) == 0
    assert len(out.read_text().splitlines()) > 261  # with min_hits 1, more rows than the reference's
    assert main(["track", str(tmp_path / "missing.txt"), "--out", str(out)]) == 1
