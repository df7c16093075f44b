import numpy as np

from windcam.features.quality import occluder_share, occlusion_fraction


def _swaying_needles(rng: np.random.Generator, n: int = 12, low: int = 0) -> np.ndarray:
    """Fine texture (a conifer's needles against the sky) shifting 3 px back and forth."""
    base = rng.integers(low, 256, (120, 130)).astype(np.uint8)
    return np.stack([base[:, 3 * (k % 2) : 3 * (k % 2) + 120] for k in range(n)])


def test_a_crowns_own_vigorous_sway_is_no_occluder():
    frames = _swaying_needles(np.random.default_rng(0))
    assert occlusion_fraction(frames) > 0.5  # the seed's measure calls it occluded
    assert occluder_share(frames) < 0.01


def test_a_passer_by_covers_its_share_of_the_window():
    frames = _swaying_needles(np.random.default_rng(1), low=60).copy()
    frames[6, :, 30:78] = 10  # a dark figure 48 px wide against a bright crown, in one frame
    assert 0.38 <= occluder_share(frames) <= 0.45  # its 48 x 120 block: 40 % of the 120 x 120 window


def test_fewer_than_two_frames_read_zero():
    assert occluder_share(np.zeros((1, 20, 20), np.uint8)) == 0.0


def test_a_segment_without_frames_has_a_reason_not_a_nan_warning():
    from windcam.features.quality import view_problem

    assert view_problem([], dark_luma=25, min_contrast=2.0) == "no frame to read"
