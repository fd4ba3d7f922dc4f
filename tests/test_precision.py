"""The precision choice (train/precision.py): fp32 on a CPU without AMX-BF16 (this one), bf16
on a CPU whose /proc/cpuinfo says amx_bf16 (unless a measured step says fp32 is faster),
an explicit precision kept, a bad one refused with exit 2 by `lenscraft train`; `fit`
records what it chose."""

import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from lenscraft.errors import InputError
from lenscraft.language.vocabulary import HIGH_LEVEL_FIELDS, field_key, field_values
from lenscraft.model import checkpoint
from lenscraft.model.config import preset
from lenscraft.model.phrases import PhraseTable
from lenscraft.train.config import TrainConfig
from lenscraft.train.data import synthetic_rows
from lenscraft.train.fit import fit
from lenscraft.train.precision import choose, cpu_flags, has_amx_bf16, read_cpuinfo

# The first processor of a Sapphire Rapids /proc/cpuinfo, shortened (flags kept as written).
AMX_CPUINFO = """processor\t: 0
vendor_id\t: GenuineIntel
model name\t: Intel(R) Xeon(R) Platinum 8480+
flags\t\t: fpu vme sse sse2 avx avx2 avx512f avx512bw avx512_bf16 avx512_fp16 amx_bf16 amx_tile amx_int8
"""
NO_AMX_CPUINFO = AMX_CPUINFO.replace(" amx_bf16 amx_tile amx_int8", "").replace("8480+", "8380")

this_cpu_has_amx = "amx_bf16" in cpu_flags(read_cpuinfo())


@pytest.mark.skipif(this_cpu_has_amx, reason="this CPU has AMX-BF16")
def test_this_cpu_without_amx_trains_in_fp32():
    choice = choose("auto", accelerator="cpu")
    assert choice.precision == "32-true"
    assert "no AMX-BF16" in choice.reason and choice.seconds == {}


def test_cpuinfo_with_amx_bf16_chooses_bf16():
    assert has_amx_bf16(AMX_CPUINFO) and not has_amx_bf16(NO_AMX_CPUINFO)
    choice = choose("auto", accelerator="cpu", cpuinfo=AMX_CPUINFO)
    assert choice.precision == "bf16-mixed"
    assert "Xeon(R) Platinum 8480+ has AMX-BF16" in choice.reason
    assert choose("auto", accelerator="cpu", cpuinfo=NO_AMX_CPUINFO).precision == "32-true"


def test_amx_choice_with_a_measured_step_keeps_the_faster():
    torch.manual_seed(0)
    net = torch.nn.Sequential(torch.nn.Linear(64, 256), torch.nn.GELU(), torch.nn.Linear(256, 64))
    x = torch.randn(128, 64)

    def step():
        net(x).square().mean().backward()

    choice = choose("auto", accelerator="cpu", cpuinfo=AMX_CPUINFO, step=step)
    assert set(choice.seconds) == {"32-true", "bf16-mixed"}
    faster = min(choice.seconds, key=choice.seconds.get)
    assert choice.precision == faster and "measured" in choice.reason


@pytest.mark.parametrize("asked", ["32-true", "bf16-mixed", "16-mixed"])
def test_explicit_precision_overrides_auto(asked):
    for cpuinfo in (AMX_CPUINFO, NO_AMX_CPUINFO):
        choice = choose(asked, accelerator="cpu", cpuinfo=cpuinfo)
        assert choice.precision == asked and choice.reason == "asked for"


def test_bad_precision_is_refused():
    with pytest.raises(InputError, match="precision: got 'fp8'"):
        choose("fp8")
    with pytest.raises(InputError, match="train config precision"):
        TrainConfig(precision="bf16")


def test_bad_precision_exits_2_through_the_cli(tmp_path):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "lenscraft", "train", "--data", "simulate", "--precision", "fp8",
           "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert "--precision: got 'fp8'" in proc.stderr and "auto" in proc.stderr
    assert not out.exists()


def random_phrases():
    g = np.random.default_rng(0)
    values = [field_values(s, f) for s, f in HIGH_LEVEL_FIELDS]
    embs = [g.normal(size=(len(v), 384)) for v in values]
    return PhraseTable([field_key(s, f) for s, f in HIGH_LEVEL_FIELDS], values,
                       [e / np.linalg.norm(e, axis=1, keepdims=True) for e in embs], "random")


@pytest.mark.skipif(this_cpu_has_amx, reason="this CPU has AMX-BF16")
def test_fit_by_default_chooses_and_records_the_precision(tmp_path):
    torch.set_num_threads(1)
    assert TrainConfig().precision == "auto"
    res = fit(synthetic_rows(64, 8, 0), synthetic_rows(16, 8, 1), preset("tiny"),
              TrainConfig(max_steps=2, batch_size=16, val_every=2), random_phrases(), tmp_path,
              accelerator="cpu", progress=False)
    assert res.precision == "32-true" and "no AMX-BF16" in res.precision_reason
    info = checkpoint.load(res.weights).info
    assert info["precision"]["precision"] == "32-true"
    assert info["train_config"]["precision"] == "auto"
    assert json.loads((tmp_path / "summary.json").read_text())["precision"] == "32-true"
