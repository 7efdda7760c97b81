"""The renderer's cameras equal COLMAP's, rendered points land where they
project, and the example-data generator is deterministic and writes ground
truth that pycolmap reads."""

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pycolmap
import pytest

from radialinit.render import (
    DivisionCamera,
    EquidistantCamera,
    PinholeCamera,
    PointLight,
    Pose,
    Quad,
    Scene,
    Texture,
    box,
    photo,
    render,
)

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE_DATA = ROOT / "example_data"


def load_generator():
    spec = importlib.util.spec_from_file_location("make_example_data", ROOT / "scripts" / "make_example_data.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


CAMERAS = [
    DivisionCamera(640, 480, 300.0, 320.0, 240.0, k=-0.36),
    DivisionCamera(160, 120, 70.0, 81.3, 58.2, k=-0.2),
    EquidistantCamera(640, 480, 290.0, 320.0, 240.0),
    EquidistantCamera(160, 120, 70.0, 79.0, 61.5),
    PinholeCamera(640, 480, 400.0, 320.0, 240.0),
]


def directions_within(rng, n, max_angle_deg):
    theta = np.radians(max_angle_deg) * np.sqrt(rng.random(n))
    phi = rng.uniform(0, 2 * np.pi, n)
    d = np.column_stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
    return d * rng.uniform(0.5, 20.0, (n, 1))


@pytest.mark.parametrize("camera", CAMERAS, ids=lambda c: f"{c.colmap_model}-{c.width}")
def test_projection_equals_colmap(camera):
    rng = np.random.default_rng(1)
    max_angle = 60.0 if isinstance(camera, PinholeCamera) else 85.0
    X = directions_within(rng, 2000, max_angle)
    ours = camera.project(X)
    colmap = camera.to_pycolmap().img_from_cam(X)
    np.testing.assert_allclose(ours, colmap, atol=1e-9 * camera.width)


@pytest.mark.parametrize("camera", CAMERAS, ids=lambda c: f"{c.colmap_model}-{c.width}")
def test_unprojection_equals_colmap_and_round_trips(camera):
    rng = np.random.default_rng(2)
    x = rng.uniform((0, 0), (camera.width, camera.height), (2000, 2))
    rays = camera.unproject(x)
    np.testing.assert_allclose(np.linalg.norm(rays, axis=1), 1.0, atol=1e-12)
    pc = camera.to_pycolmap()
    np.testing.assert_allclose(rays, pc.cam_ray_from_img(x), atol=1e-12)
    np.testing.assert_allclose(rays[:, :2] / rays[:, 2:], pc.cam_from_img(x), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(camera.project(rays), x, atol=1e-9 * camera.width)


@pytest.mark.parametrize("kwargs, name", [
    ({"width": 0}, "width"), ({"height": 2.5}, "height"), ({"f": -1.0}, "f"), ({"cx": float("nan")}, "cx"),
    ({"k": float("inf")}, "k"),
])
def test_bad_camera_arguments_raise_value_error_naming_them(kwargs, name):
    args = {"width": 64, "height": 48, "f": 30.0, "cx": 32.0, "cy": 24.0, "k": -0.2} | kwargs
    with pytest.raises(ValueError, match=name):
        DivisionCamera(**args)


def test_bad_render_arguments_raise_value_error():
    scene, _ = dot_scene((0.0, 0.0, 2.0), (0.0, 0.0, 0.0))
    camera = PinholeCamera(16, 12, 10.0, 8.0, 6.0)
    with pytest.raises(ValueError, match="ss"):
        render(scene, camera, Pose.look_at((0, 0, 0), (0, 0, 1), up=(0, -1, 0)), ss=0)
    with pytest.raises(ValueError, match="image"):
        Texture(np.zeros((4, 4)))


def test_fields_of_view():
    fov = DivisionCamera(640, 480, 300.0, 320.0, 240.0, k=-0.36).fov_deg()
    assert 149.0 < fov["diagonal"] < 151.0 and fov["horizontal"] < fov["diagonal"]
    # r = f θ: the half diagonal of 400 px is 400 / 290 rad.
    fov = EquidistantCamera(640, 480, 290.0, 320.0, 240.0).fov_deg()
    assert fov["diagonal"] == pytest.approx(2 * np.degrees(400.0 / 290.0), abs=1e-9)
    assert fov["horizontal"] == pytest.approx(2 * np.degrees(320.0 / 290.0), abs=1e-9)


def test_pose_quaternion_is_colmaps():
    pose = Pose.look_at((1.0, 2.0, 1.5), (4.0, -1.0, 0.3), roll_deg=17.0)
    np.testing.assert_allclose(pose.R @ pose.R.T, np.eye(3), atol=1e-12)
    q = pose.quaternion_wxyz()
    rot = pycolmap.Rotation3d(np.r_[q[1:], q[0]])  # pycolmap takes x, y, z, w
    np.testing.assert_allclose(rot.matrix(), pose.R, atol=1e-12)
    np.testing.assert_allclose(pose.R @ pose.center + pose.t, 0.0, atol=1e-12)


def dot_scene(position, normal_towards, size=0.2, texels=64):
    """A black square with one bright 2×2-texel dot in its centre, lit only by
    ambient light; returns the scene and the dot's world position."""
    img = np.zeros((texels, texels, 3), np.float32)
    c = texels // 2
    img[c - 1 : c + 1, c - 1 : c + 1] = 1.0
    n = np.asarray(normal_towards, float) - np.asarray(position, float)
    n /= np.linalg.norm(n)
    u = np.cross(n, (0.3, 0.5, 0.8))
    u *= size / np.linalg.norm(u)
    v = np.cross(n, u)
    quad = Quad(np.asarray(position) - 0.5 * (u + v), u, v, Texture(img))
    return Scene(objects=[quad], ambient=(1.0, 1.0, 1.0), shadows=False), quad.point(0.5, 0.5)


TARGETS = [(80.0, 60.0), (21.3, 15.7), (140.6, 100.2), (8.5, 110.1), (152.2, 7.9)]  # pixels
DOT_CASES = [(camera, target) for camera in (CAMERAS[1], CAMERAS[3], PinholeCamera(160, 120, 80.0, 80.0, 60.0))
             for target in TARGETS]


@pytest.mark.parametrize("camera, target", DOT_CASES, ids=lambda v: getattr(v, "colmap_model", None))
def test_rendered_dot_lands_at_projected_pixel(camera, target):
    pose = Pose.look_at((0.3, -0.2, 1.0), (1.5, 2.0, 0.7), roll_deg=8.0)
    d = camera.unproject([target])[0]
    world_point = pose.center + 3.0 * (pose.R.T @ d)
    scene, dot = dot_scene(world_point, pose.center)
    expected = camera.project((pose.R @ dot + pose.t)[None])[0]
    img = render(scene, camera, pose, ss=3)[:, :, 0].astype(float)
    ys, xs = np.mgrid[0 : camera.height, 0 : camera.width] + 0.5
    near = np.hypot(xs - expected[0], ys - expected[1]) < 4
    assert img[near].sum() > 0.9 * img.sum() > 0
    centroid = np.array([(xs * img)[near].sum(), (ys * img)[near].sum()]) / img[near].sum()
    np.testing.assert_allclose(expected, target, atol=1e-9)
    np.testing.assert_allclose(centroid, expected, atol=0.1)


def test_box_casts_shadow_and_edges_are_antialiased():
    floor_tex = Texture(np.full((8, 8, 3), 0.8, np.float32))
    floor = Quad((-2, -2, 0), (4, 0, 0), (0, 4, 0), floor_tex)
    block = box((0, 0, 0.25), (0.5, 0.5, 0.5), 0.0, Texture(np.full((8, 8, 3), 0.8, np.float32)))
    scene = Scene(objects=[floor, block], lights=[PointLight((1.0, 0.0, 2.0), (4.0, 4.0, 4.0))], ambient=(0.1,) * 3)
    camera = PinholeCamera(160, 120, 90.0, 80.0, 60.0)
    pose = Pose.look_at((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0))
    img = render(scene, camera, pose, ss=4)[:, :, 0]

    def value_at(point):
        x, y = camera.project((pose.R @ np.asarray(point, float) + pose.t)[None])[0]
        return img[int(y), int(x)]

    # The light at x = +1 throws the box's shadow towards -x.
    assert value_at((-0.45, 0.0, 0.0)) < 0.5 * value_at((0.6, 0.0, 0.0))
    assert value_at((-0.45, 0.0, 0.0)) == pytest.approx(0.8 * 0.1, rel=1e-3)
    # Supersampled edges take intermediate values; adaptive supersampling
    # (edges only) agrees with supersampling every pixel.
    vals = np.unique(np.round(img, 4))
    assert len(vals) > 20
    full = render(scene, camera, pose, ss=4, adaptive=False)[:, :, 0]
    assert np.abs(full - img).max() < 0.02 and np.abs(full - img).mean() < 1e-3


def test_photo_is_8bit_and_monotonic():
    ramp = np.repeat(np.linspace(0, 2, 64)[None, :, None], 3, axis=2).repeat(4, axis=0)
    out = photo(ramp)
    assert out.dtype == np.uint8 and out.shape == ramp.shape
    assert np.all(np.diff(out[0, :, 0].astype(int)) >= 0) and out[0, 0, 0] == 0 and out[0, -1, 0] == 255


def read_gt(path):
    rec = pycolmap.Reconstruction(str(path))
    (camera,) = rec.cameras.values()
    return rec, camera


def check_ground_truth_matches(path, gen, name, width, height, num_images):
    rec, camera = read_gt(path)
    true_cam = gen.scene_camera(name, width, height)
    assert camera.model.name == true_cam.colmap_model
    assert (camera.width, camera.height) == (width, height)
    np.testing.assert_allclose(camera.params, true_cam.colmap_params, rtol=1e-15)
    poses = gen.scene_poses(name, num_images)
    images = sorted(rec.images.values(), key=lambda im: im.name)
    assert len(images) == num_images == len(rec.images)
    for image, pose in zip(images, poses):
        cfw = image.cam_from_world()
        np.testing.assert_allclose(cfw.rotation.matrix(), pose.R, atol=1e-12)
        np.testing.assert_allclose(cfw.translation, pose.t, atol=1e-12)
    return rec


def test_generator_is_deterministic_and_ground_truth_parses(tmp_path):
    gen = load_generator()
    name = "room_division"
    for out in ("a", "b", "c"):
        seed = 5 if out != "c" else 6
        gen.generate(name, tmp_path / out, seed=seed, width=96, height=72, num_images=2, ss=1)
    files = sorted(p.relative_to(tmp_path / "a") for p in (tmp_path / "a").rglob("*") if p.is_file())
    assert len(files) == 5  # 2 images + 3 ground-truth files
    for f in files:
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f
    img = Path(name, "images", "room_00.jpg")
    assert (tmp_path / "a" / img).read_bytes() != (tmp_path / "c" / img).read_bytes()
    check_ground_truth_matches(tmp_path / "a" / name / "ground_truth", gen, name, 96, 72, 2)


@pytest.mark.skipif(not EXAMPLE_DATA.is_dir(), reason="example_data/ not generated")
def test_checked_in_example_data_matches_generator():
    gen = load_generator()
    total = sum(p.stat().st_size for p in EXAMPLE_DATA.rglob("*") if p.is_file())
    assert total <= 15 * 2**20
    for name in gen.SCENES:
        info = json.loads((EXAMPLE_DATA / name / "scene.json").read_text())
        assert 8 <= info["num_images"] <= 15 and info["fov_deg"]["diagonal"] >= 120
        rec = check_ground_truth_matches(EXAMPLE_DATA / name / "ground_truth", gen, name,
                                         info["width"], info["height"], info["num_images"])
        names = sorted(p.name for p in (EXAMPLE_DATA / name / "images").glob("*.jpg"))
        assert names == sorted(im.name for im in rec.images.values())
