"""Text commands: ``lenscraft translate PROMPT`` and ``lenscraft translator train``."""

from __future__ import annotations

import json
from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    @app.command()
    def translate(
        prompt: str = typer.Argument(..., help="What the shot should be, in words."),
        top_k: int = typer.Option(5, "--top-k", "-k", help="How many candidate shots to list (1-50)."),
        as_json: bool = typer.Option(False, "--json", help="Print {\"candidates\": [...]} as JSON."),
        weights: Path | None = typer.Option(None, "--weights",
                                               help="Folder of translator weights (default: shipped)."),
    ) -> None:
        """Translate a free-text prompt into the most probable shot specs (DESIGN.md §6):
        subject, setups, segments (compound moves, pace, amount, duration, cuts), style,
        and the phrases it could not map."""
        from lenscraft.text.translator import translate as run
        from lenscraft.text.translator import unsupported_reason
        from lenscraft.trajectory import warn

        cands = run(prompt, top_k, weights=weights)
        for phrase in cands[0].unsupported:
            warn(f"the prompt asks for what cannot be filmed, left out: {phrase!r} "
                 f"({unsupported_reason(phrase)})")
        if as_json:
            typer.echo(json.dumps({"candidates": [c.to_dict() for c in cands]}, indent=2))
            return
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"{len(cands)} most probable shot specs")
        table.add_column("#", justify="right")
        table.add_column("p", justify="right")
        table.add_column("subject")
        table.add_column("initial")
        table.add_column("segments")
        table.add_column("shot")
        for i, c in enumerate(cands, 1):
            d = c.spec

            def kv(part: dict) -> str:
                return ", ".join(f"{k}={'+'.join(v) if isinstance(v, list) else v}"
                                 for k, v in part.items()) or "-"

            segs = []
            for k, seg in enumerate(d.get("segments", ()), 1):
                text = kv({**seg.get("movement", {}), **{x: seg[x] for x in ("duration_s", "style")
                                                         if x in seg}})
                if seg.get("cut"):
                    text = f"CUT to {kv(seg.get('initial', {}))}: {text}"
                if seg.get("final"):
                    text += f" -> {kv(seg['final'])}"
                segs.append(f"{k}. {text}")
            shot = kv({x: d[x] for x in ("style", "duration_s") if x in d})
            table.add_row(str(i), f"{c.probability:.3f}", kv(d.get("subject", {})),
                          kv(d.get("initial", {})), "\n".join(segs) or "-", shot)
        Console().print(table)
        for note in cands[0].notes:
            typer.echo(f"note: {note}", err=True)

    translator = typer.Typer(help="Build the translator (prompt -> shot description).",
                             no_args_is_help=True)

    @translator.command("train")
    def train(
        out: Path = typer.Option(None, "--out",
                                 help="Folder for translator.safetensors + translator.json "
                                      "(default: the package's weights folder)."),
        seed: int = typer.Option(0, "--seed", help="Seed of the corpus, initialization and order."),
        n_train: int = typer.Option(36000, "--n-train", help="Training prompts."),
        n_test: int = typer.Option(1000, "--n-test", help="Held-out prompts (unseen template families)."),
        epochs: int = typer.Option(10, "--epochs"),
        threads: int = typer.Option(1, "--threads", help="torch threads (fixed for reproducibility)."),
        quiet: bool = typer.Option(False, "--quiet", help="No per-epoch progress."),
    ) -> None:
        """Rebuild the translator weights reproducibly (same seed -> same weights) and
        report Recall@k on held-out prompts from unseen template families."""
        from lenscraft.files import WEIGHTS_DIR
        from lenscraft.text.paraphrase import generate_corpus
        from lenscraft.text.training import TrainConfig, evaluate_translator, train_translator

        cfg = TrainConfig(seed=seed, n_train=n_train, n_test=n_test, epochs=epochs, threads=threads)
        log = None if quiet else (lambda msg: typer.echo(msg, err=True))
        model, info = train_translator(cfg, log=log)
        test = generate_corpus(n_test, seed + 1, "test")
        metrics = evaluate_translator(model, test)
        folder = out or WEIGHTS_DIR
        model.save(folder, {"training": info, "metrics": {"test": metrics,
                                                          "test_corpus": {"n": n_test, "seed": seed + 1,
                                                                          "split": "test"}}})
        typer.echo(json.dumps({"out": str(folder), **metrics}, indent=2))

    @translator.command("evaluate")
    def evaluate(
        weights: Path | None = typer.Option(None, "--weights",
                                               help="Folder of translator weights (default: shipped)."),
        n: int = typer.Option(1000, "--n", help="Held-out prompts (unseen template families)."),
        seed: int = typer.Option(1, "--seed", help="Seed of the held-out corpus."),
        split: str = typer.Option("test", "--split",
                                  help="'test' (unseen v1 families), 'train', 'captions' (the "
                                       "dataset captions of language/captions.py), 'v2-test' "
                                       "(unseen v2 families) or 'v2-train'."),
        whole: bool = typer.Option(False, "--whole",
                                   help="v1 splits: score the whole translator (the grammar's "
                                        "moves and profile + the setup net), not the net alone."),
        runtime: str = typer.Option("numpy", "--runtime",
                                    help="numpy (what translate uses) or torch."),
        precision: str = typer.Option(None, "--precision",
                                      help="torch runtime: encoder precision fp32, autocast or "
                                           "bf16 (default: the weights' runtime precision)."),
        misses: int = typer.Option(0, "--misses", help="v2 splits: list this many misses."),
    ) -> None:
        """Recall@1..10 of the complete shot description and per-field accuracy (v1
        splits), or the v2 metrics of docs/results.md "Translator v2" (v2 splits)."""
        import warnings

        from lenscraft.errors import InputError
        from lenscraft.text.paraphrase import caption_corpus, generate_corpus, generate_v2_corpus
        from lenscraft.text.training import evaluate_translator, evaluate_v1_whole, evaluate_v2
        from lenscraft.text.translator import Translator, _translate, load_translator

        if runtime not in ("numpy", "torch"):
            raise InputError(f"--runtime: expected numpy or torch, got {runtime!r}")
        if split not in ("test", "train", "captions", "v2-test", "v2-train"):
            raise InputError(f"--split: expected test, train, captions, v2-test or v2-train, got {split!r}")
        model = load_translator(weights, fast=runtime == "numpy")
        if precision and runtime == "torch":
            model = Translator(model.cfg, model.net, model.meta, precision=precision)
        head = {"split": split, "seed": seed, "runtime": runtime,
                "encoder_precision": model.encoder.precision}
        if split.startswith("v2-"):
            corpus = generate_v2_corpus(n, seed, split[3:])

            def one(text):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    c = _translate(model, text, 1)[0]
                return c.spec, list(c.unsupported)

            result = evaluate_v2(one, corpus)
            typer.echo(json.dumps({**head, **result["metrics"],
                                   "misses": result["misses"][:misses]}, indent=2))
            return
        corpus = caption_corpus(n, seed) if split == "captions" else generate_corpus(n, seed, split)
        metrics = evaluate_v1_whole(model, corpus) if whole else evaluate_translator(model, corpus, cache=False)
        typer.echo(json.dumps({**head, "whole": whole, **metrics}, indent=2))

    app.add_typer(translator, name="translator")
