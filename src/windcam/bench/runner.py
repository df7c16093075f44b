"""The stage graph of ``windcam bench`` and its cache.

Each :class:`Stage` names the config sections it reads and the stages it needs. Its key is
the SHA-256 of those sections' values and of its upstream stages' keys, so a changed value
changes the key of its stage and of everything downstream, and nothing else. A finished
stage writes ``OUT/.stages/<name>.json`` (key, seconds, summary); a stage whose record
holds the current key is skipped. A stage's folder ``OUT/<name>/`` carries the key it was
started with: an interrupted stage with the same key continues there (training resumes
from its last epoch, a dataset build from its finished videos); one with another key is
cleared first.
"""

from __future__ import annotations

import hashlib
import json
import logging
import shutil
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from windcam import __version__
from windcam.errors import ConfigError
from windcam.io import write_json_atomic

logger = logging.getLogger(__name__)

__all__ = ["Stage", "StageRun", "downstream", "plan", "run_stages", "stage_keys"]

STAGE_DIR = ".stages"
KEY_FILE = ".stage-key"


@dataclass(frozen=True)
class Stage:
    """One step: ``run(ctx, folder) -> summary`` (a JSON-able dict)."""

    name: str
    reads: tuple[str, ...]
    needs: tuple[str, ...]
    run: Callable[[Any, Path], dict[str, Any]]
    doc: str = ""


@dataclass(frozen=True)
class StageRun:
    """What happened to one stage: ``ran`` or ``cached``, wall seconds, its summary."""

    name: str
    status: str
    seconds: float
    summary: dict[str, Any]


def _section(config: dict[str, Any], dotted: str) -> Any:
    value: Any = config
    for part in dotted.split("."):
        value = value[part]
    return value


def stage_keys(stages: list[Stage], config: dict[str, Any]) -> dict[str, str]:
    """Cache key of every stage (stages in dependency order)."""
    keys: dict[str, str] = {}
    for s in stages:
        payload = {"stage": s.name, "version": __version__, "reads": {r: _section(config, r) for r in s.reads},
                   "needs": {n: keys[n] for n in s.needs}}
        keys[s.name] = hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()
    return keys


def plan(stages: list[Stage], wanted: Iterable[str] | None) -> list[Stage]:
    """The stages to consider: ``wanted`` and everything upstream of them (all when None)."""
    by_name = {s.name: s for s in stages}
    if wanted is None:
        return stages
    wanted = list(wanted)
    unknown = [w for w in wanted if w not in by_name]
    if unknown:
        raise ConfigError(f"unknown bench stage(s) {', '.join(unknown)}; the stages are {', '.join(by_name)}",
                          settings=("stages",))
    need: set[str] = set()
    todo = list(wanted)
    while todo:
        name = todo.pop()
        if name not in need:
            need.add(name)
            todo += by_name[name].needs
    return [s for s in stages if s.name in need]


def _record(out: Path, name: str) -> dict[str, Any] | None:
    path = out / STAGE_DIR / f"{name}.json"
    return json.loads(path.read_text()) if path.is_file() else None


def _prepare(folder: Path, key: str) -> None:
    marker = folder / KEY_FILE
    if folder.exists() and not (marker.is_file() and marker.read_text().strip() == key):
        logger.info("%s: held another configuration's work; cleared", folder)
        shutil.rmtree(folder)
    folder.mkdir(parents=True, exist_ok=True)
    marker.write_text(key + "\n")


def downstream(stages: list[Stage], names: Iterable[str]) -> set[str]:
    """``names`` and every stage that needs one of them, directly or not."""
    names = list(names)
    plan(stages, names)  # unknown names are refused
    hit = set(names)
    for s in stages:
        if any(n in hit for n in s.needs):
            hit.add(s.name)
    return hit


def run_stages(stages: list[Stage], ctx: Any, out: Path, config: dict[str, Any], *,
               wanted: Iterable[str] | None = None, rerun: Iterable[str] = (),
               on_stage: Callable[[str, str], None] | None = None) -> list[StageRun]:
    """Run (or skip) every planned stage in order; ``rerun`` names stages to run again even
    when cached (with everything downstream: the cache key covers the configuration, not
    edits to the code); ``on_stage(name, status)`` is told ``start``, ``ran`` or ``cached``."""
    keys = stage_keys(stages, config)
    forced = downstream(stages, rerun)
    done: list[StageRun] = []
    for s in plan(stages, wanted):
        rec = _record(out, s.name)
        if s.name in forced and (out / s.name).exists():
            shutil.rmtree(out / s.name)  # a forced stage starts afresh
        if rec is not None and rec.get("key") == keys[s.name] and s.name not in forced:
            done.append(StageRun(s.name, "cached", float(rec.get("seconds", 0.0)), rec.get("summary", {})))
            if on_stage:
                on_stage(s.name, "cached")
            continue
        if on_stage:
            on_stage(s.name, "start")
        folder = out / s.name
        _prepare(folder, keys[s.name])
        t0 = time.perf_counter()
        summary = s.run(ctx, folder)
        seconds = round(time.perf_counter() - t0, 1)
        (out / STAGE_DIR).mkdir(exist_ok=True)
        write_json_atomic(out / STAGE_DIR / f"{s.name}.json",
                          {"stage": s.name, "key": keys[s.name], "seconds": seconds, "summary": summary,
                           "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())})
        done.append(StageRun(s.name, "ran", seconds, summary))
        logger.info("bench stage %s: %.1f s", s.name, seconds)
        if on_stage:
            on_stage(s.name, "ran")
    return done
