"""The live page of a watch (``--serve HOST:PORT``): the standard library's HTTP server,
read-only (GET and HEAD; anything else is refused), bound to loopback unless the user
names another address.

- ``/``: the last hours' fused wind with its interval band, the counts of segments read,
  skipped and lost, and the current crown map on the latest frame; it polls for new rows.
- ``/latest.json``: the last row; ``/segments.json``: the rows the page shows;
  ``/segments.csv``: the watch's ``segments.csv`` as it is on disk; ``/crowns.png``.
"""

from __future__ import annotations

import json
import logging
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

from windcam.errors import ConfigError
from windcam.io import json_safe
from windcam.watch.run import LiveState

logger = logging.getLogger(__name__)

__all__ = ["PAGE", "LiveServer", "parse_address"]


def parse_address(text: str) -> tuple[str, int]:
    """``HOST:PORT`` (or ``:PORT``, on loopback) → (host, port); a ConfigError otherwise."""
    host, sep, port = text.rpartition(":")
    if not sep or not port.isdigit() or not 0 <= int(port) <= 65535:
        raise ConfigError(f"serve {text!r}: expected HOST:PORT, e.g. 127.0.0.1:8000", settings=("serve",))
    return (host.strip("[]") or "127.0.0.1"), int(port)


PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>windcam watch</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>
body { font: 15px/1.4 system-ui, sans-serif; margin: 1.5em; color: #222; max-width: 1000px; }
h1 { font-size: 1.3em; margin: 0 0 .3em; } .now { font-size: 2.4em; font-weight: 600; }
.muted { color: #666; } svg { width: 100%; height: 280px; border: 1px solid #ddd; background: #fff; }
img { max-width: 100%; border: 1px solid #ddd; } table { border-collapse: collapse; }
td { padding: .1em .8em .1em 0; }
</style></head><body>
<h1>windcam watch <span class="muted" id="source"></span></h1>
<div><span class="now" id="now">—</span> <span class="muted" id="when"></span></div>
<p class="muted" id="reason"></p>
<svg id="plot" viewBox="0 0 1000 280" preserveAspectRatio="none" data-points="0" role="img"
     aria-label="fused wind per segment"></svg>
<table><tr><td>segments</td><td id="rows">0</td><td>with an estimate</td><td id="estimated">0</td>
<td>without one</td><td id="no_estimate">0</td>
<td>skipped (behind)</td><td id="behind">0</td><td>lost</td><td id="lost">0</td>
<td>not read (--every)</td><td id="not_read">0</td></tr></table>
<p class="muted" id="reasons"></p>
<p class="muted">times: <span id="clock">?</span> clock; crowns: <span id="route">?</span></p>
<h2>Crown map</h2><img id="crowns" alt="crown map on the latest frame" src="crowns.png">
<script>
"use strict";
const NS = "http://www.w3.org/2000/svg";
function el(name, attrs) { const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v); return e; }
function draw(rows) {
  const svg = document.getElementById("plot");
  while (svg.firstChild) svg.removeChild(svg.firstChild);
  const pts = rows.filter(r => r.wind_kmh !== null);
  svg.setAttribute("data-points", String(pts.length));
  if (!rows.length) return;
  const t = r => Date.parse(r.t_start_utc);
  const t0 = t(rows[0]), t1 = Math.max(t(rows[rows.length - 1]), t0 + 1);
  const top = Math.max(10, ...pts.map(r => (r.hi_kmh !== null ? r.hi_kmh : r.wind_kmh))) * 1.1;
  const x = r => 40 + 950 * (t(r) - t0) / (t1 - t0), y = v => 262 - 252 * v / top;
  for (let v = 0; v <= top; v += Math.max(5, Math.round(top / 5 / 5) * 5)) {
    svg.appendChild(el("line", {x1: 40, x2: 990, y1: y(v), y2: y(v), stroke: "#eee"}));
    const lab = el("text", {x: 2, y: y(v) + 4, "font-size": 11, fill: "#888"}); lab.textContent = v;
    svg.appendChild(lab); }
  const unit = el("text", {x: 2, y: 12, "font-size": 11, fill: "#555"}); unit.textContent = "km/h";
  svg.appendChild(unit);
  // runs of consecutive rows with a reading: a segment without one (not read, lost, frozen) is a gap
  const runs = [[]];
  for (const r of rows) {
    if (r.wind_kmh === null) { if (runs[runs.length - 1].length) runs.push([]); }
    else runs[runs.length - 1].push(r);
  }
  svg.setAttribute("data-runs", String(runs.filter(run => run.length).length));
  for (const run of runs) {
    const band = run.filter(r => r.lo_kmh !== null && r.hi_kmh !== null);
    if (band.length > 1) svg.appendChild(el("polygon", {fill: "#cfe3f5", points:
      band.map(r => `${x(r)},${y(r.hi_kmh)}`).concat(band.slice().reverse().map(r => `${x(r)},${y(r.lo_kmh)}`))
          .join(" ")}));
    if (run.length > 1) svg.appendChild(el("polyline", {fill: "none", stroke: "#1f77b4", "stroke-width": 2,
      points: run.map(r => `${x(r)},${y(r.wind_kmh)}`).join(" ")}));
    else if (run.length === 1) svg.appendChild(el("circle", {cx: x(run[0]), cy: y(run[0].wind_kmh), r: 3,
      fill: "#1f77b4"}));
  }
  for (const [r, anchor] of [[rows[0], "start"], [rows[rows.length - 1], "end"]]) {
    const lab = el("text", {x: x(r), y: 278, "font-size": 11, fill: "#888", "text-anchor": anchor});
    lab.textContent = r.t_start_utc.slice(11, 19) + " UTC"; svg.appendChild(lab); }
}
async function refresh() {
  try {
    const resp = await fetch("segments.json", {cache: "no-store"});
    const doc = await resp.json();
    draw(doc.rows);
    for (const k of ["rows", "estimated", "no_estimate", "behind", "lost", "not_read"])
      document.getElementById(k).textContent = doc.counts[k];
    document.getElementById("reasons").textContent = Object.entries(doc.counts.reasons || {})
      .map(([why, n]) => `${why}: ${n}`).join("; ");
    document.getElementById("source").textContent = doc.meta.source || "";
    document.getElementById("clock").textContent = doc.meta.clock || "?";
    document.getElementById("route").textContent = doc.meta.crowns_route || "?";
    const last = doc.rows[doc.rows.length - 1];
    if (last) {
      document.getElementById("now").textContent =
        last.wind_kmh === null ? "—" :
        (doc.meta.lower_bound_kmh != null && last.wind_kmh > doc.meta.lower_bound_kmh ? "at least " : "")
          + `${last.wind_kmh.toFixed(1)} km/h`;
      document.getElementById("when").textContent = last.t_start_utc;
      document.getElementById("reason").textContent = last.reason || "";
    }
    document.getElementById("crowns").src = "crowns.png?t=" + doc.counts.rows;
  } catch (err) { document.getElementById("reason").textContent = "waiting for the watch…"; }
}
refresh(); setInterval(refresh, 2000);
</script></body></html>
"""


class LiveServer:
    """The live page on ``address`` in a daemon thread; :meth:`close` stops it."""

    def __init__(self, address: tuple[str, int], state: LiveState | None, csv_path: Path) -> None:
        handler: type[_Handler] = type("Handler", (_Handler,), {"state": state, "csv_path": csv_path})
        self._handler = handler
        try:
            self.httpd = ThreadingHTTPServer(address, handler)
        except OSError as exc:
            raise ConfigError(f"serve {address[0]}:{address[1]}: cannot listen there ({exc.strerror or exc})",
                              settings=("serve",)) from None
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, name="watch:serve", daemon=True)
        self.thread.start()

    def attach(self, state: LiveState) -> None:
        """Serve ``state`` (until then the page answers 503: the watch is starting). The
        server binds its address before the watch opens anything, so a port in use fails
        the start before any file is written."""
        self._handler.state = state

    @property
    def url(self) -> str:
        host, port = str(self.httpd.server_address[0]), int(self.httpd.server_address[1])
        return f"http://{host}:{port}/"

    def close(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


class _Handler(BaseHTTPRequestHandler):
    state: LiveState | None
    csv_path: Path
    server_version = "windcam-watch"

    def log_message(self, format: str, *args: object) -> None:
        logger.debug("serve: " + format, *args)

    def _send(self, body: bytes, kind: str, status: HTTPStatus = HTTPStatus.OK) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def do_HEAD(self) -> None:
        self.do_GET()

    def do_GET(self) -> None:
        path = self.path.split("?", 1)[0]
        if self.state is None:
            self._send(b"the watch is starting\n", "text/plain", HTTPStatus.SERVICE_UNAVAILABLE)
            return
        rows, meta, counts = self.state.snapshot()
        if path in ("/", "/index.html"):
            self._send(PAGE.encode(), "text/html; charset=utf-8")
        elif path == "/latest.json":
            self._send(json.dumps(json_safe(rows[-1] if rows else None)).encode(), "application/json")
        elif path == "/segments.json":
            doc = {"rows": rows, "meta": meta, "counts": counts}
            self._send(json.dumps(json_safe(doc)).encode(), "application/json")
        elif path == "/segments.csv":
            try:
                body = self.csv_path.read_bytes()
            except OSError:
                body = b""
            self._send(body, "text/csv; charset=utf-8")
        elif path == "/crowns.png" and self.state.crowns_png:
            self._send(self.state.crowns_png, "image/png")
        else:
            self._send(b"not found\n", "text/plain", HTTPStatus.NOT_FOUND)

    def _refuse(self) -> None:
        self._send(b"this page is read-only\n", "text/plain", HTTPStatus.METHOD_NOT_ALLOWED)

    do_POST = do_PUT = do_DELETE = do_PATCH = _refuse
