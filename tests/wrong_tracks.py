"""A coherent minority of wrong tracks, such as a moving hand's, put into a
model: shared by tests/test_mapping.py and tests/test_final_model.py."""

import copy

import numpy as np


def with_coherent_wrong_tracks(model, fraction: float, scales: tuple, seed: int = 0):
    """A copy of ``model`` in which ``fraction`` of the points have every
    observation moved radially from the principal point, by a scale drawn
    per point from ``scales`` (low, high): a coherent minority that a longer
    focal partly explains, like a moving hand's."""
    bad = copy.deepcopy(model)
    rng = np.random.default_rng(seed)
    ids = sorted(bad.points3D)
    wrong = rng.choice(ids, int(fraction * len(ids)), replace=False)
    for pid in wrong:
        scale = rng.uniform(*scales)
        for el in bad.point3D(pid).track.elements:
            cam = bad.camera(bad.image(el.image_id).camera_id)
            c = np.array([cam.principal_point_x, cam.principal_point_y])
            p2 = bad.image(el.image_id).points2D[el.point2D_idx]
            p2.xy = c + scale * (p2.xy - c)
    bad.update_point_3d_errors()
    return bad
