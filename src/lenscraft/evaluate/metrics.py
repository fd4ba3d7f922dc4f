"""Distribution and alignment metrics on feature arrays (paper appendix "Metrics").

Every function takes plain NumPy arrays, **real set first**: ``real`` (N, D) features of
reference trajectories, ``fake`` (M, D) features of generated ones. The public LensCraft
code (and E.T.'s before it) called precision/recall with the two sets swapped
(REFERENCE.md §2); here the argument order is the definition:

- precision = share of *fake* samples inside the real manifold (union of k-NN balls of
  the real samples): "are the generated trajectories realistic?";
- recall    = share of *real* samples inside the fake manifold: "is the real variety
  reproduced?";
- density   = mean number of real k-NN balls holding each fake sample, divided by k;
- coverage  = share of real samples whose k-NN ball holds at least one fake sample.

(Naeem et al. 2020, "Reliable Fidelity and Diversity Metrics for Generative Models".
Ball membership is strict, ``d < radius``, as in their definition.)

Glossary: N real samples, M generated samples, D feature width, K queries.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import scipy.linalg
from scipy.spatial.distance import cdist

from lenscraft.errors import InputError

__all__ = [
    "PRDC",
    "alignment_score",
    "alignment_scores",
    "distribution_metrics",
    "frechet_distance",
    "prdc",
    "recall_at_k",
]


# --------------------------------------------------------------------------- checks


def _features(x, name: str, min_rows: int = 1) -> np.ndarray:
    """Validate a (N, D) feature array; return it as float64."""
    arr = np.asarray(x)
    if arr.ndim != 2:
        raise InputError(f"{name}: expected a (N, D) feature array, got shape {arr.shape}")
    if not np.issubdtype(arr.dtype, np.number):
        raise InputError(f"{name}: expected numbers, got dtype {arr.dtype}")
    arr = arr.astype(np.float64)
    if not np.all(np.isfinite(arr)):
        bad = int(np.sum(~np.isfinite(arr).all(axis=1)))
        raise InputError(f"{name}: {bad} row(s) contain NaN or infinity; features must be finite")
    if arr.shape[0] < min_rows:
        raise InputError(
            f"{name}: {arr.shape[0]} sample(s) given, at least {min_rows} are needed"
        )
    return arr


def _pair(real, fake, min_rows: int = 1) -> tuple[np.ndarray, np.ndarray]:
    r = _features(real, "real", min_rows)
    f = _features(fake, "fake", min_rows)
    if r.shape[1] != f.shape[1]:
        raise InputError(
            f"real and fake feature widths differ: real has D={r.shape[1]}, fake D={f.shape[1]}"
        )
    return r, f


# --------------------------------------------------------------------------- Fréchet


def frechet_distance(real, fake, eps: float = 1e-6) -> float:
    """Fréchet distance between Gaussians fitted to two feature sets (the "FID" of the paper).

    ``FD = |mu_r - mu_f|^2 + Tr(S_r + S_f - 2 (S_r S_f)^(1/2))`` (Heusel et al. 2017).

    Parameters
    ----------
    real : (N, D) array, N >= 2
    fake : (M, D) array, M >= 2
    eps : float
        Added to both covariance diagonals only when ``sqrtm`` of the product is singular
        or not finite (the usual numerical care: few samples, D > N).

    Returns
    -------
    float, >= 0 up to rounding.

    Examples
    --------
    >>> x = np.random.default_rng(0).normal(size=(50, 4))
    >>> round(frechet_distance(x, x), 6)
    0.0
    """
    r, f = _pair(real, fake, min_rows=2)
    mu_r, mu_f = r.mean(0), f.mean(0)
    cov_r = np.atleast_2d(np.cov(r, rowvar=False))
    cov_f = np.atleast_2d(np.cov(f, rowvar=False))
    covmean = _sqrtm_product(cov_r, cov_f, eps)
    diff = mu_r - mu_f
    value = diff @ diff + np.trace(cov_r) + np.trace(cov_f) - 2.0 * np.trace(covmean)
    # FD >= 0 exactly; a tiny negative value is rounding in the trace of sqrtm
    return float(max(value, 0.0))


def _sqrtm_product(cov_r: np.ndarray, cov_f: np.ndarray, eps: float) -> np.ndarray:
    """Principal square root of ``cov_r @ cov_f`` with the usual fallbacks: an ``eps`` ridge
    when the result is not finite, and dropping an imaginary part that is only rounding."""
    covmean = scipy.linalg.sqrtm(cov_r @ cov_f)
    if isinstance(covmean, tuple):  # older scipy returned (sqrtm, errest) with disp=False
        covmean = covmean[0]
    if not np.all(np.isfinite(covmean)):
        offset = np.eye(cov_r.shape[0]) * eps
        covmean = scipy.linalg.sqrtm((cov_r + offset) @ (cov_f + offset))
    if np.iscomplexobj(covmean):
        imag = np.max(np.abs(covmean.imag)) if covmean.size else 0.0
        scale = max(1.0, float(np.max(np.abs(covmean.real))))
        if imag > 1e-3 * scale:
            raise InputError(
                f"frechet_distance: sqrtm of the covariance product has a large imaginary "
                f"part ({imag:.3g}); the features are degenerate (too few samples for D?)"
            )
        covmean = covmean.real
    return covmean


# --------------------------------------------------------------------------- PRDC


@dataclass(frozen=True)
class PRDC:
    """Precision, recall, density, coverage (Naeem et al. 2020), each a float."""

    precision: float
    recall: float
    density: float
    coverage: float

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


def _kth_neighbour_distance(x: np.ndarray, k: int) -> np.ndarray:
    """(N,) distance from each row of ``x`` (N, D) to its k-th nearest *other* row."""
    d = cdist(x, x)
    # column 0 of the sorted row is the point itself (distance 0), so index k is the k-th other
    return np.partition(d, k, axis=1)[:, k]


def prdc(real, fake, k: int = 3) -> PRDC:
    """Precision, recall, density and coverage with k-NN balls (real set first).

    Parameters
    ----------
    real : (N, D) array, N >= k + 1
    fake : (M, D) array, M >= k + 1
    k : int
        Neighbours defining each ball's radius (3 as in E.T.'s evaluation).

    Returns
    -------
    PRDC

    Examples
    --------
    >>> x = np.random.default_rng(0).normal(size=(20, 3))
    >>> prdc(x, x).to_dict()
    {'precision': 1.0, 'recall': 1.0, 'density': 1.0, 'coverage': 1.0}
    """
    if not isinstance(k, (int, np.integer)) or k < 1:
        raise InputError(f"k: expected an integer >= 1, got {k!r}")
    r, f = _pair(real, fake, min_rows=int(k) + 1)
    radius_r = _kth_neighbour_distance(r, k)  # (N,)
    radius_f = _kth_neighbour_distance(f, k)  # (M,)
    d_rf = cdist(r, f)  # (N, M)
    in_real_ball = d_rf < radius_r[:, None]  # (N, M): fake j inside real i's ball
    precision = in_real_ball.any(axis=0).mean()
    recall = (d_rf < radius_f[None, :]).any(axis=1).mean()
    density = in_real_ball.sum(axis=0).mean() / k
    coverage = (d_rf.min(axis=1) < radius_r).mean()
    return PRDC(float(precision), float(recall), float(density), float(coverage))


def distribution_metrics(real, fake, k: int = 3) -> dict[str, float]:
    """``{"fd", "precision", "recall", "density", "coverage"}`` of two feature sets
    (real first); what ``lenscraft evaluate metrics`` prints."""
    out = {"fd": frechet_distance(real, fake)}
    out.update(prdc(real, fake, k).to_dict())
    return out


# --------------------------------------------------------------------------- alignment


def alignment_scores(trajectory_emb, text_emb) -> np.ndarray:
    """Per-pair alignment: cosine similarity x 100 of row i of each array (the paper's
    "CLIP-score", computed here with the independent judge's embeddings).

    Parameters
    ----------
    trajectory_emb : (N, D) array
    text_emb : (N, D) array, paired row by row

    Returns
    -------
    (N,) array in [-100, 100]
    """
    a = _features(trajectory_emb, "trajectory_emb")
    b = _features(text_emb, "text_emb")
    if a.shape != b.shape:
        raise InputError(
            f"trajectory_emb {a.shape} and text_emb {b.shape} must have the same shape (paired rows)"
        )
    na = np.linalg.norm(a, axis=1)
    nb = np.linalg.norm(b, axis=1)
    if np.any(na == 0) or np.any(nb == 0):
        raise InputError("alignment_scores: an embedding row has zero norm; cosine is undefined")
    return 100.0 * np.sum(a * b, axis=1) / (na * nb)


def alignment_score(trajectory_emb, text_emb) -> float:
    """Mean of :func:`alignment_scores`."""
    return float(alignment_scores(trajectory_emb, text_emb).mean())


# --------------------------------------------------------------------------- retrieval


def recall_at_k(similarity, k: int | tuple[int, ...] = (1, 5, 10)) -> dict[int, float] | float:
    """Retrieval Recall@k from a (K, K) similarity matrix whose diagonal holds the true pairs
    (row = query, column = candidate).

    A query counts as found at k when fewer than k *other* candidates score at least as high
    as the true one: ties are counted against the query (pessimistic), so a constant
    similarity matrix gives R@1 = 0 for K > 1 rather than 1.

    Returns a float for an int ``k``, else ``{k: recall}`` in [0, 1].
    """
    s = np.asarray(similarity, dtype=np.float64)
    if s.ndim != 2 or s.shape[0] != s.shape[1]:
        raise InputError(f"similarity: expected a square (K, K) matrix, got shape {s.shape}")
    if s.shape[0] == 0:
        raise InputError("similarity: empty matrix")
    if not np.all(np.isfinite(s)):
        raise InputError("similarity: contains NaN or infinity")
    ks = (k,) if isinstance(k, (int, np.integer)) else tuple(k)
    for kk in ks:
        if int(kk) < 1:
            raise InputError(f"k: expected integers >= 1, got {kk!r}")
    diag = np.diag(s)
    rank = (s >= diag[:, None]).sum(axis=1) - 1  # other candidates at least as good
    out = {int(kk): float(np.mean(rank < kk)) for kk in ks}
    return out[int(k)] if isinstance(k, (int, np.integer)) else out


def load_features(path, name: str) -> np.ndarray:
    """Read a (N, D) feature array from a ``.npy`` file (or the single array of a ``.npz``);
    ``name`` is the option it came from, for error messages."""
    from pathlib import Path

    p = Path(path)
    if not p.is_file():
        raise InputError(f"{name}: no such file {str(p)!r}")
    try:
        data = np.load(p, allow_pickle=False)
    except (ValueError, OSError) as err:
        raise InputError(f"{name}: {str(p)!r} is not a NumPy .npy/.npz file ({err})") from err
    if isinstance(data, np.lib.npyio.NpzFile):
        keys = list(data.keys())
        if len(keys) != 1:
            raise InputError(f"{name}: {str(p)!r} holds arrays {keys}; expected exactly one")
        data = data[keys[0]]
    return _features(data, name)
