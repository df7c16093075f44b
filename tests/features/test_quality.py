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


def _noisy_scene(rng: np.random.Generator) -> np.ndarray:
    return rng.integers(40, 220, (96, 128)).astype(np.uint8)


def test_a_frozen_view_is_named_and_a_moving_one_is_not():
    from windcam.features.quality import FROZEN, unchanged_share, view_problem

    rng = np.random.default_rng(44)
    still = _noisy_scene(rng)
    frozen = [still.copy() for _ in range(20)]  # one picture, decoded again and again
    moving = [np.roll(still, k, axis=1) for k in range(20)]
    assert unchanged_share(frozen) == 1.0 and unchanged_share(moving) == 0.0
    assert view_problem(frozen, dark_luma=25, min_contrast=2.0, frozen_share=0.8) == FROZEN
    assert view_problem(moving, dark_luma=25, min_contrast=2.0, frozen_share=0.8) == ""
    # half frozen: the segment that holds the moment it froze is still read
    half = moving[:10] + [moving[9].copy() for _ in range(10)]
    assert 0.4 < unchanged_share(half) < 0.6
    assert view_problem(half, dark_luma=25, min_contrast=2.0, frozen_share=0.8) == ""


def test_a_slow_camera_sampled_twice_per_frame_is_not_frozen():
    """A 5 fps camera sampled at 7.4 fps: the same decoded frame (the same array) fills two
    sampling instants in a row; those are one frame, not an unchanged pair."""
    from windcam.features.quality import unchanged_share, view_problem

    rng = np.random.default_rng(45)
    distinct = [_noisy_scene(rng) for _ in range(14)]
    sampled = [distinct[int(k * 5 / 7.4)] for k in range(20)]  # repeats share the object
    assert unchanged_share(sampled) == 0.0
    assert view_problem(sampled, dark_luma=25, min_contrast=2.0, frozen_share=0.8) == ""


def test_sensor_noise_of_one_grey_level_does_not_unfreeze_a_view():
    from windcam.features.quality import unchanged_share

    rng = np.random.default_rng(46)
    still = _noisy_scene(rng).astype(np.int16)
    jitter = [np.clip(still + rng.integers(-1, 2, still.shape), 0, 255).astype(np.uint8) for _ in range(20)]
    assert unchanged_share(jitter) == 1.0
