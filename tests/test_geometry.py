import numpy as np
import pytest

from app.geometry import Similarity, fit_similarity


def _random_similarity(rng) -> Similarity:
    angle, scale = rng.uniform(-np.pi, np.pi), rng.uniform(0.3, 3.0)
    return Similarity(np.float64(scale * np.cos(angle)), np.float64(scale * np.sin(angle)), rng.normal(0, 50, 2))


def test_fit_similarity_recovers_a_known_transform_for_one_shape_and_a_batch():
    rng = np.random.default_rng(0)
    src = rng.normal(size=(4, 30, 2))
    truths = [_random_similarity(rng) for _ in range(4)]
    dst = np.stack([t.apply(s) for t, s in zip(truths, src)])
    batch = fit_similarity(src, dst)
    for k, truth in enumerate(truths):
        one = fit_similarity(src[k], dst[k])
        for fitted in (one, Similarity(batch.a[k], batch.b[k], batch.t[k])):
            np.testing.assert_allclose([fitted.a, fitted.b], [truth.a, truth.b], atol=1e-10)
            np.testing.assert_allclose(fitted.t, truth.t, atol=1e-8)


def test_one_shape_weighted_fit_equals_the_batch_fit():
    """The single-shape fast path computes the same least-squares fit as the batch code."""
    rng = np.random.default_rng(1)
    src, dst = rng.normal(size=(40, 2)), rng.normal(size=(40, 2))
    w = rng.uniform(0, 1, 40)
    w[:5] = 0.0                                            # zero weights leave points out
    one = fit_similarity(src, dst, w)
    batch = fit_similarity(src[None], dst[None], w[None])
    np.testing.assert_allclose([one.a, one.b], [batch.a[0], batch.b[0]], rtol=1e-12)
    np.testing.assert_allclose(one.t, batch.t[0], rtol=1e-12, atol=1e-12)
    left_out = fit_similarity(src[5:], dst[5:], w[5:])
    np.testing.assert_allclose(one.t, left_out.t, atol=1e-12)


def test_degenerate_shape_is_an_error():
    with pytest.raises(ValueError, match="degenerate"):
        fit_similarity(np.ones((5, 2)), np.zeros((5, 2)))
    with pytest.raises(ValueError, match="degenerate"):
        fit_similarity(np.ones((2, 5, 2)), np.zeros((2, 5, 2)))


def test_applying_one_transform_equals_the_batch_formula():
    rng = np.random.default_rng(2)
    t = _random_similarity(rng)
    p = rng.normal(size=(25, 2))
    batched = Similarity(np.array([t.a]), np.array([t.b]), t.t[None]).apply(p[None])[0]
    np.testing.assert_allclose(t.apply(p), batched, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(t.inverse().apply(t.apply(p)), p, atol=1e-10)
