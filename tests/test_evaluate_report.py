"""The report end to end on a tiny generated dataset: every engine that can run has its
rows, every engine that cannot is listed as missing (never filled in), figures are written."""

import json

import numpy as np
import pytest
import torch


@pytest.fixture(scope="module")
def tiny_world(tmp_path_factory):
    from lenscraft.dataset import generate
    from lenscraft.evaluate.baselines import train_baseline
    from lenscraft.evaluate.judge import JudgeConfig, dataset_judge_data, dataset_pairs, fit_judge

    torch.set_num_threads(1)
    root = tmp_path_factory.mktemp("report")
    data = root / "data"
    generate(data, samples=400, seed=0, workers=1)
    judge, _ = fit_judge(dataset_judge_data(data, "train"),
                         JudgeConfig(width=16, layers=1, heads=2, mlp=32, embed_dim=16, frames=10), steps=5, batch=32)
    judge.meta = {"seed": "test"}
    judge.save(root / "judge.safetensors")
    pairs = dataset_pairs(data, "train")
    for kind in ("et", "ccd"):
        train_baseline(kind, pairs.shots, pairs.captions, preset="tiny", steps=3, batch=16,
                       out=root / f"{kind}.safetensors")
    return root


def test_report_runs_available_engines_and_lists_missing_ones(tiny_world, monkeypatch):
    from lenscraft.evaluate.report import build_report

    root = tiny_world
    monkeypatch.setenv("LENSCRAFT_ET_WEIGHTS", str(root / "et.safetensors"))
    monkeypatch.setenv("LENSCRAFT_CCD_WEIGHTS", str(root / "missing_ccd.safetensors"))
    path = build_report(root / "data", root / "out", samples=8, engines=["simulator", "et", "ccd"],
                        judge_path=root / "judge.safetensors", speed=False)
    text = path.read_text()
    record = json.loads((root / "out" / "report.json").read_text())
    engines = {(r["engine"], r["subset"]) for r in record["main"]}
    for subset in {s for _, s in engines}:
        assert ("simulator", subset) in engines and ("et", subset) in engines
        assert ("ccd", subset) not in engines
    assert "ccd" in record["missing"] and "missing" in text
    for r in record["main"]:
        if r["engine"] in ("simulator", "et"):
            m = r["metrics"]
            assert {"fd", "precision", "recall", "density", "coverage", "alignment"} <= set(m)
            assert all(np.isfinite(m[k]) for k in m)
            assert 0 <= r["adherence"]["mean"] <= 1
    assert (root / "out" / "plans.png").stat().st_size > 0
    assert "## Main comparison" in text and "## Speed" in text


def test_unknown_engine_is_an_input_error(tiny_world):
    from lenscraft.errors import InputError
    from lenscraft.evaluate.report import build_report

    with pytest.raises(InputError, match="unknown engine"):
        build_report(tiny_world / "data", tiny_world / "out2", engines=["gpt"], speed=False)


def test_model_variants_are_reported_side_by_side(tiny_world):
    """--model-variant LABEL=PATH adds an engine ``model@LABEL`` per extra checkpoint; one
    that cannot be loaded is listed as missing, not filled in."""
    from test_train import random_phrases

    from lenscraft.evaluate.report import build_report
    from lenscraft.model.config import preset
    from lenscraft.train.config import TrainConfig
    from lenscraft.train.data import synthetic_rows
    from lenscraft.train.fit import fit

    root = tiny_world
    weights = fit(synthetic_rows(32, 30, 0), synthetic_rows(8, 30, 1), preset("tiny"),
                  TrainConfig(max_steps=2, batch_size=8, val_every=2), random_phrases(), root / "tiny_model",
                  accelerator="cpu", progress=False).weights
    build_report(root / "data", root / "out3", samples=8, engines=["simulator"],
                 judge_path=root / "judge.safetensors", speed=False,
                 model_variants=[f"tiny={weights}", f"gone={root / 'no_such.safetensors'}"])
    record = json.loads((root / "out3" / "report.json").read_text())
    engines = {(r["engine"], r["subset"]) for r in record["main"]}
    subsets = {s for _, s in engines}
    assert subsets and all(("model@tiny", s) in engines for s in subsets)
    assert "model@gone" in record["missing"] and not any(e == "model@gone" for e, _ in engines)
    assert "model@tiny" in (root / "out3" / "report.md").read_text()


@pytest.mark.parametrize("spec", [["nolabel"], ["=x.safetensors"], ["a=x", "a=y"], ["a,b=x"]])
def test_bad_model_variant_is_an_input_error(spec):
    from lenscraft.errors import InputError
    from lenscraft.evaluate.report import parse_model_variants

    with pytest.raises(InputError, match="--model-variant"):
        parse_model_variants(spec)


def test_model_variant_parsing():
    from pathlib import Path

    from lenscraft.evaluate.report import parse_model_variants

    assert parse_model_variants(None) == {}
    assert parse_model_variants(["600=/tmp/a.safetensors", " long = b.st "]) == {
        "600": Path("/tmp/a.safetensors"), "long": Path("b.st")}
