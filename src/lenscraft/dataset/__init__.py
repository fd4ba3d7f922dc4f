"""The training dataset: balanced sampling of shots, sharded Parquet generation (local
processes or Ray), the manifest, readers (NumPy and PyTorch) and the normalization.

>>> from lenscraft.dataset import generate, read_rows            # doctest: +SKIP
>>> generate("data/shots", samples=10_000, seed=0, workers=2)     # doctest: +SKIP
>>> rows = read_rows("data/shots", split="train")                 # doctest: +SKIP
>>> rows["camera.position"].shape                                  # doctest: +SKIP
(9000, 30, 3)
"""

from __future__ import annotations

from lenscraft.dataset.generate import GenerateSettings, generate, load_manifest
from lenscraft.dataset.normalization import Normalization, to_canonical
from lenscraft.dataset.readers import DatasetInfo, open_dataset, read_rows, row_trajectory

__all__ = [
    "DatasetInfo",
    "GenerateSettings",
    "Normalization",
    "TrajectoryDataset",
    "generate",
    "load_manifest",
    "open_dataset",
    "read_rows",
    "row_trajectory",
    "to_canonical",
]


def __getattr__(name: str):
    if name == "TrajectoryDataset":  # torch is heavy: imported on first use
        from lenscraft.dataset.torch_dataset import TrajectoryDataset

        return TrajectoryDataset
    raise AttributeError(f"module 'lenscraft.dataset' has no attribute {name!r}")
