import numpy as np
import pytest

from app.pca import PCAModel


def test_keeps_requested_variance_and_is_orthonormal():
    rng = np.random.default_rng(0)
    basis = np.linalg.qr(rng.standard_normal((10, 10)))[0]
    scales = np.array([5, 3, 2, 1, 0.5, 0.1, 0.05, 0.01, 0.01, 0.01])
    x = (rng.standard_normal((2000, 10)) * scales) @ basis.T + 7.0
    pca = PCAModel(variance=0.95).fit(x)
    ratio = pca.eigenvalues_.sum() / pca.total_variance_
    assert ratio >= 0.95 and (pca.n_components == 1 or
                             pca.eigenvalues_[:-1].sum() / pca.total_variance_ < 0.95)
    assert np.allclose(pca.components_.T @ pca.components_, np.eye(pca.n_components), atol=1e-10)
    assert np.allclose(pca.mean_, x.mean(0))
    assert np.allclose(np.sqrt(pca.eigenvalues_[:3]), scales[:3], rtol=0.08)


def test_project_reconstruct_instance_and_density():
    rng = np.random.default_rng(1)
    x = rng.standard_normal((500, 6)) @ np.diag([3, 2, 1, 0.1, 0.1, 0.1])
    pca = PCAModel(variance=0.99).fit(x)
    b = pca.project(x[:5])
    assert np.allclose(pca.instance(b), pca.reconstruct(x[:5]))
    assert np.allclose(pca.mahalanobis2(np.zeros(pca.n_components)), 0)
    assert pca.log_density(pca.mean_) > pca.log_density(pca.mean_ + 3 * pca.components_[:, 0] * np.sqrt(pca.eigenvalues_[0]))
    assert np.all(np.abs(pca.clamp(b * 100)) <= 3 * np.sqrt(pca.eigenvalues_) + 1e-12)


def test_round_trip_and_bad_input():
    x = np.random.default_rng(2).standard_normal((50, 4))
    pca = PCAModel().fit(x)
    again = PCAModel.from_arrays(pca.to_arrays("p_"), "p_")
    assert np.allclose(again.components_, pca.components_)
    with pytest.raises(ValueError, match="NaN"):
        PCAModel().fit(np.full((5, 3), np.nan))
    with pytest.raises(ValueError, match="at least 2"):
        PCAModel().fit(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="no variance"):
        PCAModel().fit(np.zeros((5, 3)))
