"""Metrics of a reconstruction, its errors against ground truth, and the
self-contained comparison report (``report.html`` with embedded PNG plots,
``report.json``).

Ground-truth errors:

* poses — the estimated model is aligned to the true one by a similarity
  (rotation from the camera orientations, scale and shift from the camera
  centres, :func:`similarity_from_poses`); then the rotation error of each
  registered image (angle of ``R_est R_trueᵀ``) and its camera-centre error
  (in ground-truth units and relative to the spread of the true centres);
* calibration — the angle between the true and the estimated viewing ray of
  each pixel on a grid inside the image circle (radius ``min(w, h) / 2``
  around the image centre), averaged over the registered images' cameras.
"""

from __future__ import annotations

import base64
import html
import io
import json
from pathlib import Path

import numpy as np
import pycolmap

from radialinit.final_model import model_rays

__all__ = [
    "reconstruction_stats",
    "camera_dict",
    "param_names",
    "similarity_from_poses",
    "pose_errors",
    "image_circle_grid",
    "ray_angle_errors_deg",
    "calibration_errors",
    "ground_truth_errors",
    "undistorted_preview",
    "radial_profile",
    "write_report",
]


def reconstruction_stats(rec) -> dict:
    """Registered images, 3-D points, mean reprojection error, mean track length."""
    rec.update_point_3d_errors()
    return {
        "num_registered_images": int(rec.num_reg_images()),
        "num_points3D": int(rec.num_points3D()),
        "num_observations": int(rec.compute_num_observations()),
        "mean_reprojection_error_px": float(rec.compute_mean_reprojection_error()),
        "mean_track_length": float(rec.compute_mean_track_length()),
    }


def param_names(cam) -> list[str]:
    """The model's parameter names in order (``f, cx, cy, k`` for ``SIMPLE_DIVISION``)."""
    return [n.strip() for n in cam.params_info.split(",")]


def camera_dict(cam) -> dict:
    """One camera of ``summary.json``: its parameters keyed by the model's
    names (:func:`param_names`) and the flag as the camera itself carries it."""
    return {
        "camera_id": int(cam.camera_id),
        "model": cam.model.name,
        "width": int(cam.width),
        "height": int(cam.height),
        "params": {n: float(v) for n, v in zip(param_names(cam), cam.params)},
        "has_prior_focal_length": bool(cam.has_prior_focal_length),
    }


# ----------------------------------------------------------------- poses


def similarity_from_poses(R_est, c_est, R_true, c_true):
    """``(s, R, t)`` with ``X_true ≈ s R X_est + t``: R is the chordal mean
    of the per-image ``R_trueᵀ R_est`` (robust to near-collinear camera paths,
    where centres alone leave a rotation free); s and t then minimise
    ``Σ |s R c_est + t − c_true|²``."""
    R_est, R_true = np.asarray(R_est, dtype=float), np.asarray(R_true, dtype=float)
    c_est, c_true = np.asarray(c_est, dtype=float), np.asarray(c_true, dtype=float)
    if len(c_est) < 2 or c_est.shape != c_true.shape or R_est.shape != R_true.shape or R_est.shape[0] != len(c_est):
        raise ValueError("need matching rotations (N, 3, 3) and centres (N, 3) for N >= 2 images")
    U, _, Vt = np.linalg.svd(np.einsum("nji,njk->ik", R_true, R_est))
    R = U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt
    a = (c_est - c_est.mean(0)) @ R.T
    b = c_true - c_true.mean(0)
    s = float(np.sum(a * b) / np.sum(a * a)) if np.sum(a * a) > 0 else 1.0
    return s, R, c_true.mean(0) - s * R @ c_est.mean(0)


def _rotation_angle_deg(R) -> float:
    """Rotation angle of R, accurate near 0 (atan2 of its sine and cosine)."""
    R = np.asarray(R, dtype=float)
    sin = np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2.0
    return float(np.degrees(np.arctan2(sin, (np.trace(R) - 1.0) / 2.0)))


def _poses_by_name(rec) -> dict:
    out = {}
    for image_id in rec.reg_image_ids():
        im = rec.image(image_id)
        out[im.name] = (im.cam_from_world().rotation.matrix(), im.projection_center(), im.camera_id)
    return out


def pose_errors(rec, gt) -> dict:
    """Rotation and camera-centre errors of ``rec``'s registered images after
    a similarity alignment of their centres to ``gt``'s (images matched by name)."""
    est, true = _poses_by_name(rec), _poses_by_name(gt)
    names = sorted(set(est) & set(true))
    if len(names) < 3:
        return {"num_compared": len(names)}
    s, R, t = similarity_from_poses(
        [est[n][0] for n in names], [est[n][1] for n in names], [true[n][0] for n in names], [true[n][1] for n in names]
    )
    c_true = np.array([true[n][1] for n in names])
    spread = float(np.sqrt(np.mean(np.sum((c_true - c_true.mean(0)) ** 2, axis=1)))) or 1.0
    rot, cen = [], []
    for n in names:
        # X_true = s R X_est + t, so the aligned cam_from_world rotation is R_est Rᵀ.
        rot.append(_rotation_angle_deg(est[n][0] @ R.T @ true[n][0].T))
        cen.append(float(np.linalg.norm(s * R @ est[n][1] + t - true[n][1])))
    rot, cen = np.array(rot), np.array(cen)
    return {
        "num_compared": len(names),
        "rotation_error_deg_median": float(np.median(rot)),
        "rotation_error_deg_mean": float(np.mean(rot)),
        "rotation_error_deg_max": float(np.max(rot)),
        "centre_error_median": float(np.median(cen)),
        "centre_error_rel_median": float(np.median(cen) / spread),
        "centre_error_rel_max": float(np.max(cen) / spread),
        "aligned_centres": {n: (s * R @ est[n][1] + t).tolist() for n in names},
        "true_centres": {n: true[n][1].tolist() for n in names},
    }


# ----------------------------------------------------------- calibration


MAX_TRUE_THETA_DEG = 89.0  # COLMAP's fisheye models stop at 90°: truth is only defined below


def image_circle_grid(width: int, height: int, step_px: float = 8.0, principal_point=None,
                      radius: float | None = None) -> np.ndarray:
    """Pixel grid inside the circle of ``radius`` (default ``min(w, h) / 2``)
    around the principal point (default the image centre)."""
    cx, cy = principal_point if principal_point is not None else (width / 2.0, height / 2.0)
    radius = min(width, height) / 2.0 if radius is None else radius
    xs, ys = np.meshgrid(np.arange(step_px / 2, width, step_px), np.arange(step_px / 2, height, step_px))
    p = np.column_stack([xs.ravel(), ys.ravel()])
    return p[np.hypot(p[:, 0] - cx, p[:, 1] - cy) <= radius]


def ray_angle_errors_deg(camera_est, camera_true, pixels) -> np.ndarray:
    """Angle between the estimated and true viewing rays of each pixel.
    A pixel the estimated model cannot unproject counts as 90°."""
    a, b = model_rays(camera_est, pixels), model_rays(camera_true, pixels)
    with np.errstate(invalid="ignore"):
        ang = np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b)))
    return np.where(np.isfinite(ang), ang, 90.0)


def true_pixels(camera_true, step_px: float = 8.0, center=None, radius: float | None = None) -> np.ndarray:
    """The grid pixels where the true camera is defined: inside the circle
    (default: radius min(w, h)/2 around its principal point), rays at most
    ``MAX_TRUE_THETA_DEG`` off the axis, and projecting back onto themselves."""
    pp = center if center is not None else (camera_true.principal_point_x, camera_true.principal_point_y)
    px = image_circle_grid(camera_true.width, camera_true.height, step_px, pp, radius)
    rays = model_rays(camera_true, px)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(rays).all(axis=1) & (rays[:, 2] >= np.cos(np.radians(MAX_TRUE_THETA_DEG)))
        back = np.asarray(camera_true.img_from_cam(np.where(ok[:, None], rays, [0.0, 0.0, 1.0])), dtype=float)
        ok &= np.linalg.norm(back - px, axis=1) < 0.1
    return px[ok]


def calibration_errors(rec, gt, step_px: float = 8.0, regions: dict | None = None) -> dict:
    """Ray-angle calibration error over the registered images' cameras (each
    against its true camera) on :func:`true_pixels`; ``regions`` maps a true
    camera id to the ``(center, radius)`` of its image circle. Reports the
    mean, median and max over all, and the mean per true camera."""
    true = {im.name: im.camera_id for im in gt.images.values()}
    per_camera = {}
    for image_id in rec.reg_image_ids():
        im = rec.image(image_id)
        if im.name not in true:
            continue
        key = (im.camera_id, true[im.name])
        if key not in per_camera:
            cam_t = gt.camera(key[1])
            center, radius = (regions or {}).get(key[1], (None, None))
            per_camera[key] = ray_angle_errors_deg(rec.camera(key[0]), cam_t, true_pixels(cam_t, step_px, center, radius))
    if not per_camera:
        return {}
    errs = np.concatenate(list(per_camera.values()))
    by_true = {}
    for (_, t), e in per_camera.items():
        by_true.setdefault(t, []).append(e)
    return {
        "ray_angle_error_deg_mean": float(np.mean(errs)),
        "ray_angle_error_deg_median": float(np.median(errs)),
        "ray_angle_error_deg_max": float(np.max(errs)),
        "ray_angle_error_deg_mean_per_camera": {str(t): float(np.mean(np.concatenate(v))) for t, v in sorted(by_true.items())},
    }


def ground_truth_errors(rec, gt_dir_or_rec, step_px: float = 8.0, regions: dict | None = None) -> dict:
    """Pose and calibration errors of ``rec`` against a COLMAP model
    (a folder with cameras/images/points3D, text or binary, or a Reconstruction)."""
    gt = gt_dir_or_rec if isinstance(gt_dir_or_rec, pycolmap.Reconstruction) else pycolmap.Reconstruction(str(gt_dir_or_rec))
    out = pose_errors(rec, gt)
    out.update(calibration_errors(rec, gt, step_px, regions))
    out["num_images_ground_truth"] = int(gt.num_images())
    out["registered_fraction"] = float(rec.num_reg_images()) / max(int(gt.num_images()), 1)
    return out


# ---------------------------------------------------------------- plots


def _png(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _figure(width=6.0, height=3.5, ncols: int = 1):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(1, ncols, figsize=(width, height))


def undistorted_preview(image, camera, fov_deg: float = 100.0) -> np.ndarray:
    """``image`` resampled (cv2.remap) into a pinhole view of horizontal field
    of view ``fov_deg`` through ``camera``'s model: straight lines should look
    straight when the model is right."""
    import cv2

    h, w = image.shape[:2]
    fp = (w / 2.0) / np.tan(np.radians(fov_deg) / 2.0)
    xs, ys = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    rays = np.column_stack([(xs.ravel() - w / 2.0) / fp, (ys.ravel() - h / 2.0) / fp, np.ones(xs.size)])
    src = np.asarray(camera.img_from_cam(rays), dtype=float)
    src = np.where(np.isfinite(src), src, -1.0)
    # COLMAP pixel centres sit at i + 0.5; cv2.remap's at i.
    mx = (src[:, 0] - 0.5).reshape(h, w).astype(np.float32)
    my = (src[:, 1] - 0.5).reshape(h, w).astype(np.float32)
    return cv2.remap(image, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)


def _preview_plot(image_path, cameras: dict) -> str:
    import cv2

    img = cv2.imread(str(image_path), cv2.IMREAD_COLOR)
    if img is None:
        return ""
    views = [("input", img[:, :, ::-1])] + [
        (name, undistorted_preview(img, cam)[:, :, ::-1]) for name, cam in cameras.items()
    ]
    fig, axes = _figure(4.0 * len(views), 3.4, ncols=len(views))
    for ax, (name, v) in zip(np.atleast_1d(axes), views):
        ax.imshow(v)
        ax.set_title(name if name == "input" else f"{name}: undistorted (100° pinhole)", fontsize=9)
        ax.axis("off")
    return _png(fig)


def _lambda_votes_plot(votes: dict, final: dict | None = None) -> str:
    """Per camera, the summed clipped λ profiles of its voting pairs: the
    profile's minimum (the vote, a dot), the λ the start used (dashed, the
    calibration's ``lambda_n``) and, from ``final`` (camera id → λ_n), the λ of
    the refined camera (dotted)."""
    fig, ax = _figure(7.0, 4.0)
    final = final or {}
    for k, (cid, v) in enumerate(sorted(votes.items())):
        colour = f"C{k}"
        lam, cost = np.asarray(v["lambda"], dtype=float), np.asarray(v["cost"], dtype=float)
        ax.plot(lam, cost, lw=1.5, color=colour, label=f"camera {cid}: summed profile of {v['num_pairs']} pairs")
        if np.isfinite(cost).any():
            i = int(np.nanargmin(cost))
            ax.plot(lam[i], cost[i], "o", color=colour, ms=6,
                    label=f"camera {cid}: vote minimum, λ = {lam[i]:.2f} (grid)")
        if v.get("chosen") is not None:
            ax.axvline(v["chosen"], color=colour, ls="--", lw=1.2,
                       label=f"camera {cid}: λ used by the start = {v['chosen']:.3f}")
        if final.get(cid) is not None and np.isfinite(final[cid]):
            ax.axvline(final[cid], color=colour, ls=":", lw=1.5,
                       label=f"camera {cid}: λ after refinement = {final[cid]:.3f}")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=1, frameon=False)
    ax.set_xlabel("λ (normalized units: λ_n = k (s / f)², s = max(w, h) / 2)")
    ax.set_ylabel("inliers lost, summed over voting pairs")
    ax.set_title("λ voted by the informative pairs")
    return _png(fig)


def _centres_plot(errors: dict) -> str:
    """Camera centres in the plane of the two main directions of the true path."""
    fig, ax = _figure(5.5, 4.5)
    axes = None
    for k, (name, e) in enumerate(errors.items()):
        if "aligned_centres" not in e:
            continue
        names = sorted(e["aligned_centres"])
        t = np.array([e["true_centres"][n] for n in names])
        if axes is None:
            mean = t.mean(0)
            axes = np.linalg.svd(t - mean)[2][:2].T
            p = (t - mean) @ axes
            ax.plot(p[:, 0], p[:, 1], "k-o", ms=4, lw=1, label="ground truth")
        a = (np.array([e["aligned_centres"][n] for n in names]) - mean) @ axes
        ax.plot(a[:, 0], a[:, 1], "x--", ms=6, lw=1, label=name, color=f"C{k}")
    if axes is None:
        return ""
    ax.set_xlabel("first principal direction of the true path")
    ax.set_ylabel("second principal direction")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    ax.set_title("Camera centres, aligned to the ground truth")
    return _png(fig)


def radial_profile(camera, num: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """``(r, θ)``: the ray angle (degrees) of ``camera`` along the horizontal
    through its principal point, from 0 to the farthest image corner, where
    the model is defined (:func:`radialinit.final_model.model_rays`; pixels
    whose ray does not project back onto them are left out)."""
    cx, cy = camera.principal_point_x, camera.principal_point_y
    r_max = max(np.hypot(x - cx, y - cy) for x in (0, camera.width) for y in (0, camera.height))
    r = np.linspace(0.0, r_max, num)
    px = np.column_stack([cx + r, np.full_like(r, cy)])
    rays = model_rays(camera, px)
    with np.errstate(invalid="ignore"):
        theta = np.degrees(np.arccos(np.clip(rays[:, 2], -1.0, 1.0)))
        ok = np.isfinite(theta)
        if camera.model.name not in ("SIMPLE_DIVISION", "SIMPLE_FISHEYE", "FISHEYE", "OPENCV_FISHEYE"):
            back = np.asarray(camera.img_from_cam(np.where(ok[:, None], rays, [0.0, 0.0, 1.0])), dtype=float)
            ok &= np.linalg.norm(back - px, axis=1) < 0.5
    return r[ok], theta[ok]


def _estimated_cameras(methods: dict, gt) -> dict:
    """True camera id → {method: its camera of that true camera's images} (largest models)."""
    true = {im.name: im.camera_id for im in gt.images.values()}
    out: dict = {}
    for method, (models, _, _) in methods.items():
        if not models:
            continue
        for image_id in models[0].reg_image_ids():
            im = models[0].image(image_id)
            if im.name in true:
                out.setdefault(true[im.name], {}).setdefault(method, models[0].camera(im.camera_id))
    return out


def _radial_profile_plot(methods: dict, gt, clip_deg: float = 1.0) -> str:
    """Per true camera: θ against pixel radius of each method's camera (its
    model named) beside the true one, and below, their difference (clipped
    at ± ``clip_deg``), where both are defined."""
    cams = _estimated_cameras(methods, gt)
    if not cams:
        return ""
    _figure()  # the Agg backend
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(cams), figsize=(5.0 * len(cams), 6.5), squeeze=False, sharex="col")
    for col, (tid, by_method) in enumerate(sorted(cams.items())):
        top, bottom = axes[0, col], axes[1, col]
        r, theta = radial_profile(gt.camera(tid))
        top.plot(r, theta, "k-", lw=2.5, label=f"true ({gt.camera(tid).model.name})")
        bottom.axhline(0.0, color="k", lw=1.5)
        for k, (method, cam) in enumerate(by_method.items()):
            re, te = radial_profile(cam)
            top.plot(re, te, "--", lw=1.3, color=f"C{k}", label=f"{method} ({cam.model.name})")
            upto = min(re.max(initial=0.0), r.max(initial=0.0))
            grid = r[r <= upto]
            diff = np.interp(grid, re, te) - np.interp(grid, r, theta)
            bottom.plot(grid, np.clip(diff, -clip_deg, clip_deg), "-", lw=1.3, color=f"C{k}", label=method)
        top.set_ylabel("ray angle θ (°)")
        top.set_title(f"true camera {tid}", fontsize=9)
        top.legend(fontsize=7)
        bottom.set_ylim(-1.05 * clip_deg, 1.05 * clip_deg)
        bottom.set_ylabel(f"θ − θ_true (°, clipped at ±{clip_deg:g})")
        bottom.set_xlabel("pixel radius from the principal point (horizontal)")
    return _png(fig)


# --------------------------------------------------------------- report

# (key, label, format, unit, better): "low" or "high" gets a verdict, None none.
_ROWS = [
    ("num_registered_images", "registered images", "{:d}", " images", "high"),
    ("registered_fraction", "registered fraction of the ground truth's images", "{:.2f}", "", "high"),
    ("num_points3D", "3-D points", "{:d}", " points", "high"),
    ("mean_reprojection_error_px", "mean reprojection error (px)", "{:.3f}", " px", "low"),
    ("mean_track_length", "mean track length (images per point)", "{:.2f}", "", "high"),
    ("num_cameras", "cameras", "{:d}", "", None),
    ("runtime_s", "time (s)", "{:.1f}", " s", "low"),
    ("rotation_error_deg_median", "rotation error, median (°)", "{:.3f}", "°", "low"),
    ("centre_error_rel_median", "camera-centre error, median (rel.)", "{:.4f}", "", "low"),
    ("ray_angle_error_deg_mean", "ray-angle calibration error, mean in image circle (°)", "{:.3f}", "°", "low"),
    ("ray_angle_error_deg_max", "ray-angle calibration error, max in image circle (°)", "{:.3f}", "°", "low"),
]


def _number(value):
    """``value`` as a finite float, or None (missing, NaN, not a number)."""
    if isinstance(value, bool) or value is None:
        return None
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if np.isfinite(v) else None


def _cell(value, fmt: str, missing: str = "not measured") -> str:
    if value is None:
        return missing
    if isinstance(value, float) and not np.isfinite(value):
        return "not defined"
    try:
        return fmt.format(value)
    except (ValueError, TypeError):
        return html.escape(str(value))


def verdict(values: dict, better: str, fmt: str, unit: str = "") -> tuple[list, str]:
    """The best methods of one metric row and its verdict line.

    ``values`` maps a method to its value (None or NaN: not compared);
    ``better`` is ``"low"`` or ``"high"``. Returns ``(best_methods, text)``:
    ``"radial best by 0.840°"`` (the margin to the next method), a tie, or
    ``""`` when fewer than two methods have a value."""
    nums = {n: v for n, v in ((n, _number(v)) for n, v in values.items()) if v is not None}
    if len(nums) < 2:
        return [], ""
    sign = 1.0 if better == "low" else -1.0
    order = sorted(nums, key=lambda n: sign * nums[n])
    shown = {n: _cell(nums[n] if "d}" not in fmt else int(nums[n]), fmt) for n in order}
    best = [n for n in order if shown[n] == shown[order[0]]]
    if len(best) > 1:
        return best, f"tie: {', '.join(best)} at {shown[order[0]]}{unit}"
    margin = abs(nums[order[0]] - nums[order[1]])
    text = fmt.format(int(round(margin)) if "d}" in fmt else margin)
    return best, f"{order[0]} best by {text}{unit} ({'lower' if better == 'low' else 'higher'} is better)"


def _camera_consistency(row: dict) -> str:
    """How the estimated cameras agree: per camera its images; for several
    cameras of one model and size, the spread of f ((max − min) / median)."""
    cams = row.get("cameras") or []
    if not cams:
        return "no model"
    images = [c.get("num_images") for c in cams]
    if len(cams) == 1:
        return f"1 camera for {images[0] if images[0] is not None else 'all'} images"
    per = ", ".join(f"camera {c['camera_id']}: {c.get('num_images', 0)} images" for c in cams)
    parts = [f"{len(cams)} cameras ({per})"]
    groups: dict = {}
    for c in cams:
        f = _number((c.get("params") or {}).get("f")) if isinstance(c.get("params"), dict) else None
        if f is not None:
            groups.setdefault((c["model"], c["width"], c["height"]), []).append(f)
    for (model, w, h), fs in groups.items():
        if len(fs) > 1:
            spread = (max(fs) - min(fs)) / float(np.median(fs))
            parts.append(f"{model} {w}x{h}: f {min(fs):.1f} to {max(fs):.1f} px, spread {100 * spread:.1f}% over {len(fs)} cameras")
    return "; ".join(parts)


def _lambda_n(cam: dict):
    p = cam.get("params")
    if not isinstance(p, dict) or cam.get("model") not in ("SIMPLE_DIVISION", "DIVISION") or "k" not in p:
        return None
    f = p.get("f") or (p["fx"] * p["fy"]) ** 0.5
    return float(p["k"] * (max(cam["width"], cam["height"]) / 2.0 / f) ** 2)


def _common_image(methods: dict):
    """An image registered in every method's largest model (else in the first one's)."""
    sets = [{m[0].image(i).name for i in m[0].reg_image_ids()} for m, _, _ in methods.values() if m]
    if not sets:
        return None
    common = set.intersection(*sets)
    return min(common) if common else min(sets[0])


def write_report(out_dir, image_dir, methods: dict, ground_truth=None, ground_truth_path=None) -> dict:
    """``report.json`` and a self-contained ``report.html`` in ``out_dir``.

    ``methods`` maps a method name to ``(models, summary, lambda_votes)``: its
    reconstructions (largest first), its ``summary.json`` content and its
    per-camera λ votes (:func:`radialinit.pipeline.map_database`; or None).
    ``ground_truth`` is a model folder or a ``pycolmap.Reconstruction``; the
    report names ``ground_truth_path`` (default: ``ground_truth`` if it is a
    path)."""
    out_dir = Path(out_dir)
    gt = None
    if ground_truth is not None:
        gt = ground_truth if isinstance(ground_truth, pycolmap.Reconstruction) else pycolmap.Reconstruction(str(ground_truth))
    if ground_truth_path is None and ground_truth is not None and not isinstance(ground_truth, pycolmap.Reconstruction):
        ground_truth_path = ground_truth
    rows, errors = {}, {}
    for name, (models, summary, _) in methods.items():
        row = {k: v for k, v in summary.items() if k not in ("models", "init")}
        row["init"] = {k: v for k, v in summary["init"].items() if k not in ("pairs",)}
        row["num_cameras"] = len(summary.get("cameras") or [])
        if gt is not None and models:
            errors[name] = ground_truth_errors(models[0], gt)
            row.update({k: v for k, v in errors[name].items() if not k.endswith("centres")})
        rows[name] = row
    gt_text = None
    if ground_truth is not None:
        gt_text = str(ground_truth_path) if ground_truth_path is not None else "given as a pycolmap.Reconstruction"
    report = {"image_dir": str(image_dir), "ground_truth": gt_text, "methods": rows, "verdicts": {}}
    for key, label, fmt, unit, better in _ROWS:
        if better and any(key in r for r in rows.values()):
            best, text = verdict({n: r.get(key) for n, r in rows.items()}, better, fmt, unit)
            if text:
                report["verdicts"][key] = {"best": best, "text": text}
    (out_dir / "report.json").write_text(json.dumps(report, indent=2))

    plots = []
    voted = next(((n, v) for n, (_, _, v) in methods.items() if v), None)
    if voted:
        final = {int(c["camera_id"]): _lambda_n(c) for c in rows[voted[0]].get("cameras") or []}
        plots.append(("λ votes", _lambda_votes_plot(voted[1], final)))
    name = _common_image(methods)
    if name is not None:
        previews = {}
        for method, (models, _, _) in methods.items():
            if models:
                image = next((models[0].image(i) for i in models[0].reg_image_ids() if models[0].image(i).name == name),
                             None)
                if image is not None:
                    previews[method] = models[0].camera(image.camera_id)
        plots.append((f"Undistorted preview of {name}", _preview_plot(Path(image_dir) / name, previews)))
    if errors:
        plots.append(("Camera centres", _centres_plot(errors)))
        plots.append(("Radial profiles: ray angle against pixel radius", _radial_profile_plot(methods, gt)))
    (out_dir / "report.html").write_text(_html(report, plots))
    return report


def _camera_table(report: dict) -> str:
    """Per method, per camera: model, size, images, named parameters, λ_n."""
    rows = []
    for n, r in report["methods"].items():
        for c in r.get("cameras") or []:
            p = c["params"] if isinstance(c["params"], dict) else dict(enumerate(c["params"]))
            params = ", ".join(f"{k} = {v:.5g}" for k, v in p.items())
            lam = _lambda_n(c)
            rows.append(f"<tr><td>{html.escape(n)}</td><td>{c['camera_id']}</td><td>{html.escape(c['model'])}</td>"
                        f"<td>{c['width']}x{c['height']}</td><td>{c.get('num_images', 'not counted')}</td>"
                        f"<td>{html.escape(params)}</td><td>{'' if lam is None else f'{lam:.4f}'}</td></tr>")
    if not rows:
        return ""
    return ("<h2>Estimated cameras</h2><table><tr><th>method</th><th>camera</th><th>model</th><th>size</th>"
            "<th>registered images</th><th>parameters</th><th>λ_n</th></tr>" + "".join(rows) + "</table>")


def _html(report: dict, plots) -> str:
    names = list(report["methods"])
    head = "".join(f"<th>{html.escape(n)}</th>" for n in names) + "<th>verdict</th>"
    body = []
    for key, label, fmt, unit, better in _ROWS:
        if not any(key in report["methods"][n] for n in names):
            continue
        v = report["verdicts"].get(key, {"best": [], "text": ""})
        cells = "".join(
            f"<td{' class=best' if n in v['best'] else ''}>"
            f"{_cell(report['methods'][n].get(key), fmt, 'no model' if not report['methods'][n].get('num_registered_images') else 'not measured')}</td>"
            for n in names)
        body.append(f"<tr><th>{html.escape(label)}</th>{cells}<td class=verdict>{html.escape(v['text'])}</td></tr>")
    cons = "".join(f"<td>{html.escape(_camera_consistency(report['methods'][n]))}</td>" for n in names)
    body.append(f"<tr><th>camera consistency across images</th>{cons}<td></td></tr>")
    inits = "".join(f"<td><code>{html.escape(_init_text(report['methods'][n]['init']))}</code></td>" for n in names)
    body.append(f"<tr><th>initialisation</th>{inits}<td></td></tr>")
    figs = "".join(
        f"<h2>{html.escape(t)}</h2><img alt='{html.escape(t)}' src='data:image/png;base64,{b}'>" for t, b in plots if b
    )
    gt = report["ground_truth"]
    gt_html = (f"<code>{html.escape(gt)}</code>" if gt else
               "none (the rows above are what separates the methods without it: reprojection error, track "
               "length, the cameras and their consistency, and the undistorted previews)")
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>radialinit comparison</title>"
        "<style>body{font-family:sans-serif;margin:2em;max-width:1400px}table{border-collapse:collapse;margin-bottom:1em}"
        "td,th{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:top}img{max-width:100%}"
        "td.best{font-weight:bold;background:#d9f2d9}td.verdict{font-style:italic}"
        "</style></head><body><h1>radialinit: our initialisation vs COLMAP</h1>"
        f"<p>Images: <code>{html.escape(report['image_dir'])}</code>; ground truth: {gt_html}</p>"
        "<p>Best value per row in bold on green, with its margin to the next method in the last column.</p>"
        f"<table><tr><th></th>{head}</tr>{''.join(body)}</table>{_camera_table(report)}{figs}</body></html>"
    )


def _init_text(init: dict) -> str:
    if init.get("fallback"):
        return f"COLMAP's default initialisation instead of ours: {init['fallback']}"
    if "initial_pair" not in init:
        return f"{init.get('method')}: COLMAP chooses the pair, the pose and the camera"
    pair = init["initial_pair"]
    cams = "; ".join(
        f"camera {cid}: lambda_n {c['lambda_n']:.3f} ({c['num_lambda_pairs']} pairs), f {c['focal']:.1f} px "
        f"({c['num_focal_pairs']} pairs), pp from the {c['principal_point_source']}"
        for cid, c in init.get("calibration", {}).items() if c.get("trusted"))
    passed = init.get("initial_pairs_passed_over") or []
    passed_text = f" ({len(passed)} pairs with more inliers or parallax passed over: their seeds did not grow)" \
        if passed else ""
    return (f"{cams}. Initial pair {pair['pair'][0]} / {pair['pair'][1]}: {pair['num_inliers']} inliers, "
            f"median triangulation angle {pair['tri_angle_deg']:.1f} deg{passed_text}")
