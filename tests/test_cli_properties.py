"""The CLI under random option values (issue #33): every option of every command, drawn from
its declared type (integers and floats of any size and sign, NaN and infinities, any text,
awkward paths), ends in exit 0, 1 or 2 with at most one error line — never a traceback.

The library's heavy work (rendering, training, decoding a whole video) is replaced by a
stand-in that stops the run once the command line and the inputs have been checked, so
each example takes milliseconds; what is tested is the checking."""

from __future__ import annotations

from pathlib import Path

import pytest
import typer
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.conftest import ECCC, TREE_VIDEO
from windcam.cli import app, main
from windcam.errors import WindcamError

PG = ECCC / "en_climate_hourly_BC_1096453_01-2022_P1H.csv"


class ReachedWork(WindcamError):
    """Raised by the stand-ins: the run got past every check."""

    exit_code = 0


#: command → (its positional arguments, the library calls replaced by a stand-in).
COMMANDS: dict[tuple[str, ...], tuple[list[str], list[str]]] = {
    ("estimate",): ([str(TREE_VIDEO)], ["windcam.estimate.video._estimate_into"]),
    ("track",): (["{det}"], []),
    ("sim",): ([], ["windcam.sim.run.run_sim"]),
    ("detector", "frames"): ([str(TREE_VIDEO)], ["windcam.detect.video.sample_frames"]),
    ("detector", "run"): (["default", str(TREE_VIDEO)], ["windcam.detect.video.detect_video"]),
    ("weather", "show"): ([str(PG)], []),
    ("weather", "parse"): ([str(PG)], []),
    ("weather", "fetch"): ([], ["windcam.weather.fetch.fetch_bulk_hourly",
                                "windcam.weather.fetch.fetch_geomet_hourly"]),
    ("calibrate",): (["{tmp}"], ["windcam.calibrate.calibrate_runs"]),
    ("bench",): ([], ["windcam.bench.run_bench"]),
    ("watch",): (["{tmp}"], ["windcam.watch.run._loop"]),
}


def _command(path: tuple[str, ...]):
    command = typer.main.get_command(app)
    for name in path:
        command = command.commands[name]  # type: ignore[attr-defined]
    return command


def _value(param, tmp: str) -> st.SearchStrategy[str]:
    """A value of the option's declared type (its annotation), or of no type at all."""
    kind = param.type_descriptor.annotation
    text = st.text(max_size=12).filter(lambda t: not t.startswith("-"))
    if kind is int:
        return st.one_of(st.integers(-10**12, 10**12).map(str), text)
    if kind is float:
        return st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr), text)
    if kind is Path or kind == list[Path]:
        return st.one_of(st.sampled_from([f"{tmp}/new", f"{tmp}/a file", f"{tmp}/a file/under", tmp,
                                          "/proc/windcam-x", f"{tmp}/x.png", f"{tmp}/x.csv", ""]), text)
    return st.one_of(text, st.sampled_from(["auto", "default", "onnx", "0", "1,2,3,4", "2024-05-01T12:00:00Z"]))


def _options(command) -> list:
    return [p for p in command.params if p.opts[0].startswith("-") and p.name not in ("help", "config")]


@st.composite
def command_lines(draw, tmp: str) -> list[str]:
    path = draw(st.sampled_from(sorted(COMMANDS)))
    positional, _ = COMMANDS[path]
    command = _command(path)
    args = [*path, *(a.format(tmp=tmp, det=f"{tmp}/det.txt") for a in positional)]
    options = _options(command)
    chosen = draw(st.lists(st.sampled_from(options), max_size=4, unique_by=lambda p: p.name)) if options else []
    for p in [o for o in options if o.required and o not in chosen] + chosen:
        flag = max(p.opts, key=len)
        if getattr(p, "is_flag", False):
            args.append(flag)
        else:
            args += [flag, draw(_value(p, tmp))]
    return args


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cli")
    (tmp / "a file").write_text("x")
    (tmp / "det.txt").write_text("1,-1,10,10,20,20,0.9,-1,-1,-1\n2,-1,11,10,20,20,0.9,-1,-1,-1\n")
    return tmp


@pytest.fixture(scope="module")
def stand_ins():
    """The library's heavy calls raise :class:`ReachedWork` (exit 0) for the module's tests."""
    import importlib

    mp = pytest.MonkeyPatch()

    def reached(*args, **kwargs):
        raise ReachedWork("reached the work")

    for _, targets in COMMANDS.values():
        for target in targets:
            module, _, name = target.rpartition(".")
            mp.setattr(importlib.import_module(module), name, reached)
    yield
    mp.undo()


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_option_values_never_give_a_traceback(data, workdir, stand_ins, capsys, monkeypatch):
    monkeypatch.chdir(workdir)
    args = data.draw(command_lines(str(workdir)))
    code = main(args)  # an unexpected exception escapes here and fails the test with its traceback
    err = capsys.readouterr().err
    assert code in (0, 1, 2), (args, code, err)
    assert "Traceback" not in err, (args, err)
    assert len([line for line in err.splitlines() if line.startswith("error:")]) <= 1, (args, err)
