"""DBSCAN on a detection's 3D points: scikit-learn, Open3D or scipy's k-d tree, one definition.

A core point has at least ``min_samples`` points, itself included, within ``eps``; the backends
(scikit-learn; Open3D with ``pip install 'vrpc[open3d]'``; scipy's k-d tree with
connected components, 2–3× less CPU time on the few hundred points of one detection) give the
same core clusters up to renumbering; a border point within ``eps`` of two clusters may join
either (DBSCAN leaves that open). :func:`voxel_downsample` thins a cloud first.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.errors import DependencyNotInstalled

FloatArray = NDArray[np.float64]


DbscanBackend = Literal["auto", "sklearn", "open3d", "scipy"]
"""Which DBSCAN implementation: ``sklearn``, ``open3d`` (``auto`` prefers it when installed, else
scikit-learn), or ``scipy`` (the pipeline's default): the same definition on scipy's k-d tree with
connected components, 2–3× less CPU time on the few hundred points of one detection."""


def available_backends() -> tuple[str, ...]:
    """The DBSCAN backends importable here, e.g. ``("sklearn", "scipy")``."""
    out = ["sklearn", "scipy"]
    try:
        import open3d  # noqa: F401
    except ImportError:
        pass
    else:
        out.append("open3d")
    return tuple(out)


def load_backend(backend: DbscanBackend) -> None:
    """Import the backend's library now, not on the first frame clustered in a loop.

    scikit-learn takes about a second to import.

    Raises:
        DependencyNotInstalled: ``open3d`` was asked for and is not installed.
    """
    if backend == "auto":
        backend = "open3d" if "open3d" in available_backends() else "sklearn"
    if backend == "sklearn":
        import sklearn.cluster  # noqa: F401
    elif backend == "open3d":
        try:
            import open3d  # noqa: F401
        except ImportError as exc:
            raise DependencyNotInstalled("DBSCAN backend 'open3d'", "open3d") from exc


def dbscan(
    points: FloatArray, eps: float, min_samples: int, backend: DbscanBackend = "sklearn"
) -> NDArray[np.intp]:
    """DBSCAN labels of N×3 points (``-1``: noise; clusters ``0..K-1``).

    Args:
        points: N×3 points [m].
        eps: Neighbourhood radius [m].
        min_samples: Points (the point itself included) within ``eps`` that make a core point.
        backend: Implementation.

    Raises:
        DependencyNotInstalled: ``open3d`` was asked for and is not installed.
    """
    if len(points) == 0:
        return np.zeros(0, dtype=np.intp)
    if backend == "auto":
        backend = "open3d" if "open3d" in available_backends() else "sklearn"
    if backend == "scipy":
        return _dbscan_kdtree(np.asarray(points, dtype=np.float64), eps, min_samples)
    if backend == "open3d":
        try:
            import open3d as o3d
        except ImportError as exc:
            raise DependencyNotInstalled("DBSCAN backend 'open3d'", "open3d") from exc
        pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, np.float64)))
        labels = np.asarray(pcd.cluster_dbscan(eps=eps, min_points=min_samples))
        return labels.astype(np.intp)
    from sklearn.cluster import DBSCAN

    return np.asarray(
        DBSCAN(eps=eps, min_samples=min_samples, algorithm="ball_tree").fit_predict(points),
        dtype=np.intp,
    )


def _dbscan_kdtree(points: FloatArray, eps: float, min_samples: int) -> NDArray[np.intp]:
    """DBSCAN on scipy's k-d tree and connected components.

    Core points within ``eps`` of each other form clusters (connected components); a border point
    joins the cluster of its lowest-index core neighbour.

    The clusters of core points are exactly DBSCAN's; a border point within ``eps`` of two clusters
    may get the other one than scikit-learn gives it (DBSCAN leaves that choice open).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    n = len(points)
    pairs = cKDTree(points).query_pairs(eps, output_type="ndarray")
    deg = np.bincount(pairs.ravel(), minlength=n) + 1  # the point itself counts
    core = deg >= min_samples
    both = core[pairs[:, 0]] & core[pairs[:, 1]]
    cp = pairs[both]
    graph = coo_matrix((np.ones(len(cp)), (cp[:, 0], cp[:, 1])), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    labels = np.where(core, comp, -1)
    one = pairs[core[pairs[:, 0]] ^ core[pairs[:, 1]]]
    if len(one):
        c_idx = np.where(core[one[:, 0]], one[:, 0], one[:, 1])
        b_idx = np.where(core[one[:, 0]], one[:, 1], one[:, 0])
        first = np.full(n, n, dtype=np.intp)
        np.minimum.at(first, b_idx, c_idx)
        border = (~core) & (first < n)
        labels[border] = comp[first[border]]
    out = np.full(n, -1, dtype=np.intp)
    ok = labels >= 0
    if np.any(ok):
        _, first_seen = np.unique(labels[ok], return_index=True)
        order = np.argsort(first_seen)  # clusters numbered by their first point
        remap = np.empty(len(order), dtype=np.intp)
        remap[order] = np.arange(len(order))
        _, inv = np.unique(labels[ok], return_inverse=True)
        out[ok] = remap[inv.ravel()]
    return out


def voxel_downsample(points: FloatArray, voxel_m: float) -> FloatArray:
    """One point (the mean) per occupied cubic voxel of edge ``voxel_m`` [m]."""
    if voxel_m <= 0 or len(points) == 0:
        return points
    keys = np.floor(points / voxel_m).astype(np.int64)
    _, inv, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    sums = np.zeros((len(counts), 3))
    np.add.at(sums, inv, points)
    return sums / counts[:, None]
