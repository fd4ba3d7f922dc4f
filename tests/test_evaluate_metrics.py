"""Metrics against independent references: scipy sqrtm / eigenvalues for FD, the PyPI
``prdc`` package for precision/recall/density/coverage (real set first)."""

import contextlib
import io
import json

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from lenscraft.errors import InputError
from lenscraft.evaluate.metrics import (
    alignment_score,
    alignment_scores,
    distribution_metrics,
    frechet_distance,
    prdc,
    recall_at_k,
)

prdc_ref = pytest.importorskip("prdc")


def _fd_reference_sqrtm(a, b):
    mu1, mu2 = a.mean(0), b.mean(0)
    s1, s2 = np.cov(a, rowvar=False), np.cov(b, rowvar=False)
    covmean = scipy.linalg.sqrtm(s1 @ s2).real
    return float(((mu1 - mu2) ** 2).sum() + np.trace(s1 + s2 - 2 * covmean))


def _fd_reference_eig(a, b):
    # Tr((S1 S2)^1/2) = sum of sqrt of the (real, non-negative) eigenvalues of S1 S2
    mu1, mu2 = a.mean(0), b.mean(0)
    s1, s2 = np.cov(a, rowvar=False), np.cov(b, rowvar=False)
    r1 = scipy.linalg.sqrtm(s1).real
    ev = np.linalg.eigvalsh(r1 @ s2 @ r1)
    return float(((mu1 - mu2) ** 2).sum() + np.trace(s1) + np.trace(s2) - 2 * np.sqrt(np.clip(ev, 0, None)).sum())


def _prdc_reference(real, fake, k):
    with contextlib.redirect_stdout(io.StringIO()):  # the package prints sample counts
        return prdc_ref.compute_prdc(real_features=real, fake_features=fake, nearest_k=k)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("n,m,d", [(64, 64, 8), (100, 70, 16), (40, 90, 3)])
def test_frechet_matches_scipy_references(seed, n, m, d):
    rng = np.random.default_rng(seed)
    real = rng.normal(size=(n, d))
    fake = rng.normal(loc=0.3, scale=1.5, size=(m, d)) @ rng.normal(size=(d, d)) * 0.5
    ours = frechet_distance(real, fake)
    assert ours == pytest.approx(_fd_reference_sqrtm(real, fake), abs=1e-6, rel=1e-6)
    assert ours == pytest.approx(_fd_reference_eig(real, fake), abs=1e-6, rel=1e-6)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("k", [1, 3, 5])
@pytest.mark.parametrize("n,m,d", [(60, 60, 8), (80, 50, 4), (30, 100, 16)])
def test_prdc_matches_pypi_prdc(seed, k, n, m, d):
    rng = np.random.default_rng(100 + seed)
    real = rng.normal(size=(n, d)).astype(np.float32)
    fake = rng.normal(loc=0.4, scale=1.3, size=(m, d)).astype(np.float32)
    ours = prdc(real, fake, k).to_dict()
    ref = _prdc_reference(real, fake, k)
    for key in ("precision", "recall", "density", "coverage"):
        assert ours[key] == pytest.approx(float(ref[key]), abs=1e-6), key


def test_real_first_precision_is_about_fake_samples():
    # fake = a tight cluster inside the real cloud: every fake is realistic (P = 1), but the
    # real variety is not reproduced (R small). Swapping the arguments would flip this.
    rng = np.random.default_rng(3)
    real = rng.normal(size=(200, 2))
    fake = rng.normal(scale=0.05, size=(200, 2))
    m = prdc(real, fake, 3)
    assert m.precision == 1.0
    assert m.recall < 0.2
    swapped = prdc(fake, real, 3)
    assert swapped.recall == 1.0 and swapped.precision < 0.2


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(4, 60),
    d=st.integers(1, 12),
    k=st.integers(1, 3),
    seed=st.integers(0, 2**31 - 1),
)
def test_identical_sets_are_perfect(n, d, k, seed):
    x = np.random.default_rng(seed).normal(size=(n, d))
    assert frechet_distance(x, x) == pytest.approx(0.0, abs=1e-6 * (1 + np.trace(np.atleast_2d(np.cov(x.T)))))
    m = prdc(x, x, k)
    assert m.precision == 1.0 and m.recall == 1.0 and m.coverage == 1.0
    assert m.density == pytest.approx(1.0)


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(5, 50),
    m=st.integers(5, 50),
    d=st.integers(1, 10),
    seed=st.integers(0, 2**31 - 1),
)
def test_metric_ranges_and_fd_symmetry(n, m, d, seed):
    rng = np.random.default_rng(seed)
    real, fake = rng.normal(size=(n, d)), rng.normal(1.0, 2.0, size=(m, d))
    out = distribution_metrics(real, fake, k=3)
    assert set(out) == {"fd", "precision", "recall", "density", "coverage"}
    assert out["fd"] >= 0.0
    for key in ("precision", "recall", "coverage"):
        assert 0.0 <= out[key] <= 1.0
    assert 0.0 <= out["density"] <= n / 3
    assert frechet_distance(fake, real) == pytest.approx(out["fd"], rel=1e-5, abs=1e-6)


def test_fd_of_shifted_gaussians_is_the_squared_shift():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(4000, 3))
    assert frechet_distance(x, x + np.array([3.0, 0.0, 4.0])) == pytest.approx(25.0, rel=1e-9)


def test_fd_handles_more_dims_than_samples():
    rng = np.random.default_rng(1)
    value = frechet_distance(rng.normal(size=(10, 32)), rng.normal(size=(12, 32)))
    assert np.isfinite(value) and value >= 0


@pytest.mark.parametrize(
    "real,fake,match",
    [
        (np.zeros((10, 3)), np.zeros((10, 4)), "widths differ"),
        (np.zeros((10,)), np.zeros((10, 3)), r"\(N, D\)"),
        (np.full((10, 3), np.nan), np.zeros((10, 3)), "NaN"),
    ],
)
def test_bad_inputs_are_input_errors(real, fake, match):
    with pytest.raises(InputError, match=match):
        distribution_metrics(real, fake)


def test_too_few_samples_for_k():
    rng = np.random.default_rng(0)
    with pytest.raises(InputError, match="at least 4"):
        prdc(rng.normal(size=(3, 2)), rng.normal(size=(10, 2)), k=3)
    with pytest.raises(InputError, match="k"):
        prdc(rng.normal(size=(10, 2)), rng.normal(size=(10, 2)), k=0)


def test_alignment_scores():
    rng = np.random.default_rng(0)
    a = rng.normal(size=(20, 8))
    assert np.allclose(alignment_scores(a, 3.0 * a), 100.0)
    assert np.allclose(alignment_scores(a, -a), -100.0)
    b = rng.normal(size=(20, 8))
    expected = 100 * np.sum(a * b, 1) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1)
    assert np.allclose(alignment_scores(a, b), expected)
    assert alignment_score(a, b) == pytest.approx(expected.mean())
    with pytest.raises(InputError, match="same shape"):
        alignment_scores(a, b[:5])


@settings(max_examples=30, deadline=None)
@given(k=st.integers(2, 40), seed=st.integers(0, 2**31 - 1))
def test_recall_at_k_against_argsort(k, seed):
    rng = np.random.default_rng(seed)
    s = rng.normal(size=(k, k))
    rank = np.array([np.where(np.argsort(-row) == i)[0][0] for i, row in enumerate(s)])
    out = recall_at_k(s, (1, 2, 5))
    for kk in (1, 2, 5):
        assert out[kk] == pytest.approx(np.mean(rank < kk))
    assert recall_at_k(s + 100 * np.eye(k), 1) == 1.0


def test_recall_at_k_counts_ties_against_the_query():
    assert recall_at_k(np.ones((5, 5)), 1) == 0.0
    assert recall_at_k(np.ones((5, 5)), 5) == 1.0


def _run_cli(args):
    from lenscraft.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(args)
    return code, out.getvalue(), err.getvalue()


def test_cli_metrics_json(tmp_path):
    rng = np.random.default_rng(0)
    real, fake = rng.normal(size=(50, 6)), rng.normal(0.5, 1.0, size=(40, 6))
    np.save(tmp_path / "R.npy", real)
    np.save(tmp_path / "F.npy", fake)
    code, out, _ = _run_cli(
        ["evaluate", "metrics", "--real", str(tmp_path / "R.npy"), "--fake", str(tmp_path / "F.npy"), "--json"]
    )
    assert code == 0
    got = json.loads(out)
    ref = distribution_metrics(real, fake, 3)
    assert set(got) == {"fd", "precision", "recall", "density", "coverage"}
    for key, value in ref.items():
        assert got[key] == pytest.approx(value)


def test_cli_metrics_errors_exit_2(tmp_path):
    np.save(tmp_path / "R.npy", np.zeros((10, 3)))
    np.save(tmp_path / "F.npy", np.zeros((10, 4)))
    code, _, err = _run_cli(
        ["evaluate", "metrics", "--real", str(tmp_path / "R.npy"), "--fake", str(tmp_path / "F.npy")]
    )
    assert code == 2 and "widths differ" in err
    code, _, err = _run_cli(
        ["evaluate", "metrics", "--real", str(tmp_path / "missing.npy"), "--fake", str(tmp_path / "F.npy")]
    )
    assert code == 2 and "missing.npy" in err
