"""``windcam watch``: live wind from a camera stream, segment by segment."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer

from windcam.cli._common import err_console


def watch(
    source: Annotated[str, typer.Argument(help="rtsp:// | http(s):// | udp:// | tcp:// URL, a V4L2 device "
                                               "(/dev/video0), a file still being written (MPEG-TS, Matroska, "
                                               "fragmented MP4), or a folder that receives video files.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder: segments.csv (appended, fsynced per row, "
                                                          "rotated daily), watch.json.")],
    model: Annotated[str, typer.Option("--model", help="default | default-cnn | default-grey | a regression "
                                                       "checkpoint or .onnx, as for estimate.")] = "default",
    detector: Annotated[str, typer.Option("--detector", help="default | yolo | onnx | vegetation | a .pt / .onnx "
                                                             "file, as for estimate.")] = "default",
    crowns: Annotated[Optional[str], typer.Option("--crowns", help="The crowns to read, as for estimate "
                                                                   "(boxes, a crowns.json, a detections.txt); "
                                                                   "default: a crown map over the recent stream "
                                                                   "(estimate.crowns.window_s).")
                      ] = None,
    c_min: Annotated[Optional[float], typer.Option("--c-min", help="Drop trees below this mean confidence.")] = None,
    fusion: Annotated[Optional[str], typer.Option("--fusion", help="weighted | expected | mean | max.")] = None,
    camera: Annotated[Optional[str], typer.Option("--camera", help="auto | fixed | moving.")] = None,
    start_utc: Annotated[Optional[str], typer.Option("--start-utc", help="UTC instant of the stream's first frame "
                                                                          "(default: the arrival clock, or a dated "
                                                                          "file name).")] = None,
    every: Annotated[Optional[int], typer.Option("--every", help="Read one segment in N.")] = None,
    serve: Annotated[Optional[str], typer.Option("--serve", help="HOST:PORT of a read-only live page, e.g. "
                                                                 "127.0.0.1:8000 (0.0.0.0:PORT serves every "
                                                                 "network: your choice).")] = None,
    retry_forever: Annotated[bool, typer.Option("--retry-forever", help="Keep reopening a stream that never "
                                                                       "opened or answers HTTP 4xx (default: "
                                                                       "end with an error).")] = False,
    config: Annotated[Optional[Path], typer.Option("--config", "-c", help="WatchConfig YAML (estimate: …).")] = None,
) -> None:
    """Read a live source for as long as it runs: one JSON line per 2.7 s segment on stdout,
    the same row in --out/segments.csv."""
    from windcam.config import load_config, validate_config
    from windcam.watch import WatchConfig
    from windcam.watch import watch as run_watch

    cfg = load_config(config, WatchConfig) if config else WatchConfig()
    est = {k: v for k, v in {"c_min": c_min, "fusion": fusion, "camera": camera}.items() if v is not None}
    top = {"every": every} if every is not None else {}
    if retry_forever:
        top["retry_forever"] = True
    if est or top:
        doc = cfg.model_dump()
        doc.update(top)
        doc["estimate"] = {**doc["estimate"], **est}
        cfg = validate_config(WatchConfig, doc, source="the command line")
    servers = []
    if serve is not None:  # bound first: a port in use fails the start before anything is opened or written
        from windcam.watch.server import LiveServer, parse_address

        servers.append(LiveServer(parse_address(serve), None, out / "segments.csv"))

    def start_page(state) -> None:
        for server in servers:
            server.attach(state)
            err_console.print(f"live page: {server.url}", highlight=False)

    def line(row: dict) -> None:
        from windcam.io import json_safe

        sys.stdout.write(json.dumps(json_safe(row)) + "\n")
        sys.stdout.flush()

    try:
        result = run_watch(source, out, model=model, detector=detector, cfg=cfg, crowns=crowns, start_utc=start_utc,
                           on_row=line, state_hook=start_page)
    finally:
        for server in servers:
            server.close()
    reasons = "".join(f" ({why}: {n})" for why, n in result.reasons.items())
    err_console.print(f"{result.rows} segments, {result.estimated} with an estimate, {result.behind} skipped "
                      f"(behind), {result.lost} lost, {result.not_read} not read (--every), {result.no_estimate} "
                      f"without an estimate{reasons}; {out / 'segments.csv'}", highlight=False)
