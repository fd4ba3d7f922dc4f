"""Counts and histograms of a dataset, from its manifest (the shards are only checked
against their SHA-256s, not decoded)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from lenscraft.dataset.readers import open_dataset
from lenscraft.dataset.sampling import FIELD_KEYS

#: the columns shown, in order
STAT_COLUMNS = (
    *(f"resolved.{k}" for k in FIELD_KEYS), *FIELD_KEYS, "moving", "subject.class",
    "subject.motion", "split",
)


def dataset_stats(root: str | Path) -> dict[str, Any]:
    """``{"rows", "shards", "value_counts": {column: {value: count}}, "rejections"}``."""
    info = open_dataset(root)
    m = info.manifest
    counts = m.get("value_counts", {})
    ordered = {c: counts[c] for c in STAT_COLUMNS if c in counts}
    ordered.update({c: v for c, v in counts.items() if c not in ordered})
    return {"rows": m["rows"], "shards": len(info.shards), "value_counts": ordered,
            "rejections": m.get("rejections", {}), "settings": m["settings"]}


def write_histograms(stats: dict[str, Any], out_dir: str | Path) -> list[Path]:
    """One PNG bar chart per column group (high level asked, high level resolved, subjects
    and splits, low level, rejections) into ``out_dir``. Returns the paths written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lenscraft.trajectory import write_text_atomic

    out_dir = Path(out_dir)
    counts = stats["value_counts"]
    groups = {
        "high_level_resolved": [f"resolved.{k}" for k in FIELD_KEYS],
        "high_level_asked": list(FIELD_KEYS),
        "subjects_and_splits": ["moving", "subject.class", "subject.motion", "split"],
        "low_level": sorted(c for c in counts if c.startswith("instruction.")),
    }
    written = []
    for name, cols in groups.items():
        cols = [c for c in cols if c in counts]
        if not cols:
            continue
        ncol = 2
        nrow = -(-len(cols) // ncol)
        fig, axes = plt.subplots(nrow, ncol, figsize=(13, 2.8 * nrow), squeeze=False)
        for ax, col in zip(axes.flat, cols):
            values = list(counts[col])
            ax.bar(range(len(values)), [counts[col][v] for v in values], color="#4a78b5")
            ax.set_xticks(range(len(values)), values, rotation=60, ha="right", fontsize=7)
            ax.set_title(col, fontsize=9)
        for ax in list(axes.flat)[len(cols):]:
            ax.axis("off")
        fig.suptitle(f"{name.replace('_', ' ')} — {stats['rows']:,} shots", fontsize=11)
        fig.subplots_adjust(left=0.05, right=0.98, top=1 - 0.35 / nrow, bottom=1.3 / (2.8 * nrow),
                            hspace=1.5, wspace=0.12)
        written.append(_save(fig, out_dir / f"{name}.png", write_text_atomic))
        plt.close(fig)
    if stats["rejections"]:
        fig, ax = plt.subplots(figsize=(7, 3))
        names = list(stats["rejections"])
        ax.barh(names, [stats["rejections"][n] for n in names], color="#b5574a")
        ax.set_title("rejections (redrawn rows) by reason", fontsize=10)
        fig.subplots_adjust(left=0.4, right=0.97)
        written.append(_save(fig, out_dir / "rejections.png", write_text_atomic))
        plt.close(fig)
    return written


def _save(fig, path: Path, write) -> Path:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    return write(path, buf.getvalue())
