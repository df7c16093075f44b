"""Checkpoints are safetensors with a JSON header; pickles are refused without being run."""

from __future__ import annotations

import io
import pickle
import zipfile

import numpy as np
import pytest
import torch

from windcam.errors import CheckpointError
from windcam.models import create_model
from windcam.models.backend import export_onnx, open_backend
from windcam.models.checkpoint import check_compatible, load_checkpoint, save_checkpoint

CLIP = {"clip_s": 2.7, "n_frames": 20, "out_size": 32, "stride_s": 1.0, "crop_xyxy": None, "crop_size": [1280, 720]}


def _header(model):
    return {"model": "phase1-cnn", "in_channels": 20, "task": "regression", "bins_kmh": [5, 10, 15, 20, 25, 30, 35],
            "norm": {"mean": 0.4, "std": 0.2}, "clip": CLIP, "history": [{"epoch": 1, "val_loss": 3.0}]}


@pytest.fixture
def checkpoint(tmp_path):
    torch.manual_seed(0)
    model = create_model("phase1-cnn", task="regression").eval()
    path = save_checkpoint(tmp_path / "m.safetensors", _header(model),
                           {f"model.{k}": v for k, v in model.state_dict().items()})
    return path, model


def test_round_trip_gives_the_same_model(checkpoint):
    path, model = checkpoint
    ck = load_checkpoint(path)
    assert ck.header["clip"] == CLIP and ck.header["history"][0]["val_loss"] == 3.0
    assert ck.header["format"] == "windcam-checkpoint/1"
    x = torch.randn(3, 20, 32, 32)
    with torch.no_grad():
        assert torch.equal(ck.build_model()(x), model(x))


def test_a_header_length_that_starts_like_a_pickle_still_loads(tmp_path):
    """A header of 0x..80 bytes makes the file's first byte 0x80, a pickle's first byte;
    such a checkpoint (one in 32 of the lengths safetensors writes) is still read."""
    model = create_model("phase1-cnn", task="regression").eval()
    tensors = {f"model.{k}": v for k, v in model.state_dict().items()}
    path = tmp_path / "m.safetensors"
    for pad in range(256):
        save_checkpoint(path, _header(model) | {"note": "x" * pad}, tensors)
        if path.read_bytes()[:1] == b"\x80":
            break
    assert path.read_bytes()[:1] == b"\x80"
    assert load_checkpoint(path).header["note"] == "x" * pad


class _Hostile:
    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        import os

        return (os.system, (f"touch {self.marker}",))


def test_hostile_pickle_is_refused_and_never_runs(tmp_path):
    marker = tmp_path / "pwned"
    evil = tmp_path / "evil.pt"
    evil.write_bytes(pickle.dumps(_Hostile(marker)))
    with pytest.raises(CheckpointError, match="pickle"):
        load_checkpoint(evil)
    with pytest.raises(CheckpointError):
        open_backend(evil, backend="torch")
    assert not marker.exists()
    # as torch.save writes it: a zip archive holding the pickle
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("archive/data.pkl", pickle.dumps(_Hostile(marker)))
    zipped = tmp_path / "evil_zip.pt"
    zipped.write_bytes(buf.getvalue())
    with pytest.raises(CheckpointError, match="zip"):
        load_checkpoint(zipped)
    assert not marker.exists()


@pytest.mark.parametrize("content", [b"", b"not a model at all", b"\xff" * 8 + b"{" + b"x" * 10])
def test_other_files_are_refused_with_a_clear_error(tmp_path, content):
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(content)
    with pytest.raises(CheckpointError, match=r"bad\.safetensors"):
        load_checkpoint(bad)


def test_a_safetensors_file_without_header_is_refused(tmp_path):
    from safetensors.numpy import save_file

    save_file({"w": np.zeros(3, np.float32)}, str(tmp_path / "plain.safetensors"))
    with pytest.raises(CheckpointError, match="without a windcam header"):
        load_checkpoint(tmp_path / "plain.safetensors")


def test_mismatched_data_names_every_difference(checkpoint):
    ck = load_checkpoint(checkpoint[0])
    with pytest.raises(CheckpointError, match=r"input channels 20 vs 21.*clip.out_size 32 vs 64"):
        check_compatible(ck.header, in_channels=21, clip=CLIP | {"out_size": 64}, where="dataset X")
    check_compatible(ck.header, in_channels=20, clip=CLIP, where="dataset X")


def test_onnx_export_matches_pytorch(checkpoint, tmp_path):
    path, model = checkpoint
    onnx_path = export_onnx(path, tmp_path / "m.onnx")
    ort = open_backend(onnx_path, backend="onnx", threads=1)
    assert ort.header["model"] == "phase1-cnn"
    x = np.random.default_rng(0).normal(size=(4, 20, 32, 32)).astype(np.float32)
    with torch.no_grad():
        ref = model(torch.from_numpy(x)).numpy()
    assert np.abs(ort(x) - ref).max() < 1e-4
