"""The configuration layer shared by every stage.

Each stage declares one frozen pydantic model derived from :class:`StageConfig`; every
field carries its unit and default (from SPEC) in its description. :func:`load_config`
reads YAML into such a model and turns validation problems into :class:`ConfigError`
messages that name the file, the key and the closest valid key, or the value and the
allowed range.

Example
-------
>>> from windcam.weather.config import WeatherConfig
>>> cfg = WeatherConfig.model_validate({"lst_offset_h": -5})
>>> cfg.lst_offset_h
-5.0
"""

from __future__ import annotations

import difflib
import logging
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, ValidationError

from windcam.errors import ConfigError

logger = logging.getLogger(__name__)

__all__ = ["StageConfig", "dump_config", "load_config", "validate_config"]


class StageConfig(BaseModel):
    """Base of every stage's config: unknown keys are errors, instances are immutable."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)


C = TypeVar("C", bound=StageConfig)


def _model_at(model: type[BaseModel], loc: tuple[Any, ...]) -> type[BaseModel] | None:
    """The (nested) model class that owns the key at ``loc[:-1]``."""
    current: type[BaseModel] = model
    for part in loc[:-1]:
        if isinstance(part, int):
            continue
        field = current.model_fields.get(str(part))
        if field is None:
            return None
        ann = field.annotation
        candidates = [ann, *getattr(ann, "__args__", ())]
        nested = [c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)]
        if not nested:
            return None
        current = nested[0]
    return current


def _range_of(model: type[BaseModel] | None, name: str) -> str:
    if model is None or name not in model.model_fields:
        return ""
    lo = hi = None
    lo_open = hi_open = False
    for meta in model.model_fields[name].metadata:
        for attr, is_open, is_lo in (("ge", False, True), ("gt", True, True),
                                     ("le", False, False), ("lt", True, False)):
            value = getattr(meta, attr, None)
            if value is None:
                continue
            if is_lo:
                lo, lo_open = value, is_open
            else:
                hi, hi_open = value, is_open
    if lo is None and hi is None:
        return ""
    left = ("(" if lo_open else "[") + ("-inf" if lo is None else f"{lo:g}")
    right = ("inf" if hi is None else f"{hi:g}") + (")" if hi_open else "]")
    return f"{left}, {right}"


def _format_error(model: type[BaseModel], err: Mapping[str, Any], source: str) -> str:
    loc = tuple(err["loc"])
    key = ".".join(str(p) for p in loc)
    owner = _model_at(model, loc)
    if err["type"] == "extra_forbidden":
        valid = sorted(owner.model_fields) if owner is not None else []
        close = difflib.get_close_matches(str(loc[-1]), valid, n=1, cutoff=0.5)
        hint = f"; did you mean '{close[0]}'?" if close else ""
        return f"{source}: unknown key '{key}'{hint} (valid keys: {', '.join(valid)})"
    value = err.get("input")
    allowed = _range_of(owner, str(loc[-1])) if loc and err["type"] in _RANGE_ERRORS else ""
    if allowed:
        return f"{source}: {key} = {value!r} is out of range; allowed range is {allowed}"
    msg = str(err["msg"]).removeprefix("Value error, ")
    return f"{source}: {key} = {value!r}: {msg}" if key else f"{source}: {msg}"


#: pydantic error types that mean "outside the field's numeric bounds".
_RANGE_ERRORS = frozenset({"greater_than", "greater_than_equal", "less_than", "less_than_equal"})


def validate_config(model: type[C], data: dict[str, Any] | None, *, source: str = "<config>") -> C:
    """Validate a mapping against ``model``; raise :class:`ConfigError` naming ``source``."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: expected a mapping of keys to values, got {type(data).__name__}")
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        messages = [_format_error(model, e, source) for e in exc.errors()]
        raise ConfigError("; ".join(messages)) from None


def load_config(path: str | Path, model: type[C], *, section: str | None = None) -> C:
    """Load a YAML file (optionally one top-level ``section`` of it) into ``model``.

    Parameters
    ----------
    path : str or Path
        YAML file.
    model : type
        A :class:`StageConfig` subclass.
    section : str, optional
        Take only this top-level key of the file (a missing section means defaults).

    Raises
    ------
    ConfigError
        The file is missing or not YAML, a key is unknown, or a value is invalid.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read config file ({exc.strerror or exc})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({exc})") from None
    if section is not None and isinstance(data, dict):
        data = data.get(section, {})
    logger.debug("loaded config %s for %s", path, model.__name__)
    return validate_config(model, data, source=str(path))


def dump_config(config: StageConfig) -> str:
    """The config as YAML text (every field, defaults included)."""
    return yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False)
