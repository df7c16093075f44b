"""The config layer: unknown keys with a close match, ranges, file errors."""

from __future__ import annotations

import pytest
from pydantic import Field, ValidationError

from windcam.config import StageConfig, dump_config, load_config, validate_config
from windcam.errors import ConfigError
from windcam.weather.config import FetchConfig, WeatherConfig


class Inner(StageConfig):
    blur_threshold: float = Field(80.0, ge=0, description="Laplacian variance.")


class Outer(StageConfig):
    clip_s: float = Field(2.7, gt=0, le=60, description="Clip length, s.")
    frames: int = Field(20, ge=2, le=200, description="Frames per clip.")
    quality: Inner = Inner()


def test_defaults():
    cfg = Outer()
    assert cfg.clip_s == 2.7 and cfg.frames == 20 and cfg.quality.blur_threshold == 80.0
    assert WeatherConfig().lst_offset_h is None and FetchConfig().retries == 3


def test_unknown_key_names_file_key_and_closest(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("clip_sec: 3\n")
    with pytest.raises(ConfigError) as info:
        load_config(f, Outer)
    msg = str(info.value)
    assert str(f) in msg and "'clip_sec'" in msg and "did you mean 'clip_s'" in msg


def test_unknown_nested_key(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("quality:\n  blur_treshold: 50\n")
    with pytest.raises(ConfigError, match=r"quality\.blur_treshold.*did you mean 'blur_threshold'"):
        load_config(f, Outer)


def test_out_of_range_names_field_value_range(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("frames: 1\n")
    with pytest.raises(ConfigError) as info:
        load_config(f, Outer)
    msg = str(info.value)
    assert "frames = 1" in msg and "[2, 200]" in msg and str(f) in msg
    with pytest.raises(ConfigError, match=r"clip_s = -1.*\(0, 60\]"):
        validate_config(Outer, {"clip_s": -1})


def test_section_and_frozen(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("weather:\n  lst_offset_h: -5\nother: 1\n")
    cfg = load_config(f, WeatherConfig, section="weather")
    assert cfg.lst_offset_h == -5.0
    with pytest.raises(ValidationError, match="frozen_instance"):
        cfg.lst_offset_h = 3  # type: ignore[misc]
    assert "lst_offset_h: -5.0" in dump_config(cfg)


def test_bad_files(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "nope.yaml", Outer)
    f = tmp_path / "bad.yaml"
    f.write_text("a: [1,\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_config(f, Outer)
    f.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match="mapping"):
        load_config(f, Outer)


def test_wrong_type(tmp_path):
    with pytest.raises(ConfigError, match="frames = 'many'"):
        validate_config(Outer, {"frames": "many"})
