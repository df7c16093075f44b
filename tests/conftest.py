"""Common fixtures: the real data vendored in tests/data (see tests/data/SOURCES.md), a
local HTTP server, and a guard that fails any test reaching beyond loopback."""

from __future__ import annotations

import http.server
import importlib.util
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data"
BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
ECCC = DATA / "eccc"
MOT15 = DATA / "mot15"
TREE_VIDEO = DATA / "video" / "tree_window.mp4"


def write_plain_station(path: Path, start: str, offsets_h: list[float], winds: list[float]) -> Path:
    """A plain station CSV (``time_utc,wind_kmh``) with ``winds`` at ``start`` + ``offsets_h`` hours."""
    import pandas as pd

    t = pd.Timestamp(start) + pd.to_timedelta(offsets_h, unit="h")
    pd.DataFrame({"time_utc": t.strftime("%Y-%m-%dT%H:%M:%SZ"), "wind_kmh": winds}).to_csv(path, index=False)
    return path


def fixture_path(path: Path) -> Path:
    """``path`` under tests/data; a missing fixture fails the test (it never skips)."""
    if not path.exists():
        pytest.fail(f"test fixture {path} is missing: tests/data is part of the repository (see SOURCES.md)")
    return path


_LOOPBACK = ("127.", "localhost", "::1")


@pytest.fixture(autouse=True)
def network_attempts(monkeypatch: pytest.MonkeyPatch) -> list[object]:
    """Tests may talk to loopback only: any other connection attempt raises, and is recorded
    in the returned list (for code that swallows the error, e.g. Ultralytics' online checks;
    a test asserts the list is empty). Name resolution is blocked the same way."""
    import socket

    attempts: list[object] = []
    real_connect = socket.socket.connect
    real_getaddrinfo = socket.getaddrinfo

    def guarded(self: socket.socket, address: object) -> object:
        host = address[0] if isinstance(address, tuple) else str(address)
        if isinstance(host, str) and (host.startswith(_LOOPBACK) or self.family == socket.AF_UNIX):
            return real_connect(self, address)
        attempts.append(address)
        raise RuntimeError(f"test tried to reach the network: {address!r}")

    def resolve(host: object, *args: object, **kwargs: object) -> object:
        if host is None or (isinstance(host, str) and host.startswith(_LOOPBACK)):
            return real_getaddrinfo(host, *args, **kwargs)  # type: ignore[arg-type]
        attempts.append(host)
        raise socket.gaierror(f"test tried to resolve {host!r}")

    monkeypatch.setattr(socket.socket, "connect", guarded)
    monkeypatch.setattr(socket, "getaddrinfo", resolve)
    return attempts


@pytest.fixture(scope="session")
def bench_script() -> Callable[[str], object]:
    """Load a script under benchmarks/ as a module: ``bench_script("motion/crown_tracks.py")``."""

    def load(rel: str) -> object:
        spec = importlib.util.spec_from_file_location(Path(rel).stem, BENCHMARKS / rel)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod

    return load


@pytest.fixture(scope="session")
def phase2_video(tmp_path_factory) -> Path:
    """A small simulated multi-tree video (6 s, 480×270, 15 fps) beside its station files."""
    from windcam.sim.config import SimConfig
    from windcam.sim.run import run_sim

    cfg = SimConfig(preset="phase2", days=1, minutes=0.1, fps=15, width=480, height=270, seed=21,
                    vehicle_speed_mps=0.0, start_date="2024-06-01", end_date="2024-06-02")
    return run_sim(cfg, tmp_path_factory.mktemp("p2") / "sim").videos[0]


@pytest.fixture(scope="session")
def eccc_dir() -> Path:
    return fixture_path(ECCC)


@pytest.fixture(scope="session")
def tree_video() -> Path:
    return fixture_path(TREE_VIDEO)


@dataclass
class Reply:
    """One scripted HTTP answer."""

    status: int = 200
    body: bytes = b""
    headers: dict[str, str] = field(default_factory=dict)
    delay_s: float = 0.0
    content_length: int | None = None  # announce this length (to fake truncation)


@dataclass
class LocalServer:
    """An HTTP server on 127.0.0.1 answering from a script; records every request."""

    url: str
    routes: dict[str, list[Reply]]
    requests: list[str]

    def script(self, path: str, *replies: Reply) -> None:
        """Answer ``path`` with these replies in turn (the last one repeats)."""
        self.routes[path] = list(replies)

    def serve(self, path: str, answer: Callable[[str], Reply]) -> None:
        """Answer ``path`` with ``answer(full request path with query)``."""
        self.routes[path] = answer  # type: ignore[assignment]

    def hits(self, path: str) -> int:
        return sum(1 for r in self.requests if r.split("?")[0] == path)


@pytest.fixture
def http_server() -> Iterator[LocalServer]:
    routes: dict[str, list[Reply]] = {}
    requests: list[str] = []

    class Handler(http.server.BaseHTTPRequestHandler):
        def log_message(self, *args: object) -> None:  # quiet
            pass

        def do_GET(self) -> None:
            requests.append(self.path)
            queue = routes.get(self.path.split("?")[0])
            if not queue:
                self.send_error(404, "no such route")
                return
            if callable(queue):
                reply = queue(self.path)
            else:
                reply = queue.pop(0) if len(queue) > 1 else queue[0]
            if reply.delay_s:
                time.sleep(reply.delay_s)
            self.send_response(reply.status)
            for k, v in reply.headers.items():
                self.send_header(k, v)
            length = reply.content_length if reply.content_length is not None else len(reply.body)
            self.send_header("Content-Length", str(length))
            self.end_headers()
            try:
                self.wfile.write(reply.body)
            except (BrokenPipeError, ConnectionResetError):
                pass
            self.close_connection = True

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    server.daemon_threads = True
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield LocalServer(url=f"http://127.0.0.1:{server.server_address[1]}", routes=routes,
                          requests=requests)
    finally:
        server.shutdown()
        server.server_close()


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory) -> Path:
    from tests.tiny_dataset import make_dataset

    return make_dataset(tmp_path_factory.mktemp("tiny") / "ds")


@pytest.fixture(scope="session")
def tiny_flow_dataset(tmp_path_factory) -> Path:
    from tests.tiny_dataset import make_dataset
    from windcam.dataset.flow import add_flow

    root = make_dataset(tmp_path_factory.mktemp("tinyflow") / "ds", seed=1)
    add_flow(root)
    return root
