"""The Python API in pycolmap's style: ``radialinit.incremental_mapping`` on a
database made by pycolmap calls (the README's hloc-style example), the
package's exports, ``repr(TwoViewResult)`` and the public docstrings."""

import hashlib
import inspect
import shutil
from pathlib import Path

import numpy as np
import pycolmap
import pytest

import radialinit
from radialinit import api, database, division, pipeline
from radialinit.errors import ReconstructionError

EXAMPLE = Path(__file__).resolve().parents[1] / "example_data"
COURTYARD = EXAMPLE / "courtyard_equidistant"
SHORT = ["courtyard_03.jpg", "courtyard_04.jpg", "courtyard_05.jpg"]
THREADS = 2

database.quiet_colmap()


def _sha(path):
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def pycolmap_db(tmp_path_factory):
    """Features and matches made by pycolmap alone, as an hloc user has them."""
    root = tmp_path_factory.mktemp("api")
    images = root / "images"
    images.mkdir()
    for name in SHORT:
        shutil.copyfile(COURTYARD / "images" / name, images / name)
    db = root / "database.db"
    pycolmap.extract_features(db, images, camera_mode=pycolmap.CameraMode.SINGLE,
                              extraction_options=pycolmap.FeatureExtractionOptions(num_threads=THREADS))
    pycolmap.match_exhaustive(db, matching_options=pycolmap.FeatureMatchingOptions(num_threads=THREADS))
    return db, images


def _options(**kw):
    return radialinit.ReconstructOptions(num_threads=THREADS, show_progress=False, **kw)


def test_incremental_mapping_like_pycolmap_leaves_the_database_unchanged(pycolmap_db, tmp_path):
    db, images = pycolmap_db
    digest = _sha(db)
    models = radialinit.incremental_mapping(db, images, tmp_path / "sparse", _options())
    assert isinstance(models, dict) and list(models) == [0]
    rec = models[0]
    assert isinstance(rec, pycolmap.Reconstruction) and rec.num_reg_images() == 3
    (cam,) = rec.cameras.values()
    assert cam.model.name == "SIMPLE_DIVISION"
    # The division fit of this equidistant lens: f 294.56, lambda_n -0.45 (k -0.3834).
    assert cam.params[0] == pytest.approx(294.56, rel=0.05)
    assert division.k_to_lambda_n(cam.params[3], cam.params[0], 320.0) == pytest.approx(-0.4525, abs=0.08)
    assert _sha(db) == digest  # worked on a copy
    assert sorted(p.name for p in (tmp_path / "sparse").iterdir()) == ["0"]  # the copy is gone too
    on_disk = pycolmap.Reconstruction(str(tmp_path / "sparse" / "0"))
    assert on_disk.num_reg_images() == 3 and on_disk.num_points3D() == rec.num_points3D()
    # An earlier run is not mixed with a new one.
    with pytest.raises(ReconstructionError, match="already holds models \\(0\\).*overwrite"):
        radialinit.incremental_mapping(db, images, tmp_path / "sparse", _options())


def test_incremental_mapping_writes_into_the_database_only_when_asked(pycolmap_db, tmp_path):
    src, images = pycolmap_db
    db = tmp_path / "mine.db"
    shutil.copyfile(src, db)
    (tmp_path / "sparse" / "7").mkdir(parents=True)  # a stale model folder
    models = radialinit.incremental_mapping(db, images, tmp_path / "sparse",
                                            _options(modify_input_database=True, overwrite=True))
    assert models and sorted(p.name for p in (tmp_path / "sparse").iterdir()) == [str(i) for i in models]
    with pycolmap.Database.open(db) as d:
        (cam,) = d.read_all_cameras()
    assert cam.model.name == "SIMPLE_DIVISION" and cam.has_prior_focal_length  # our calibrated camera, written


def test_incremental_mapping_refuses_what_is_not_a_database_of_these_images(pycolmap_db, tmp_path):
    db, images = pycolmap_db
    junk = tmp_path / "junk.db"
    junk.write_bytes(b"no database")
    with pytest.raises(ReconstructionError, match="not a COLMAP database"):
        radialinit.incremental_mapping(junk, images, tmp_path / "out")
    other = tmp_path / "images"
    other.mkdir()
    shutil.copyfile(images / SHORT[0], other / SHORT[0])
    shutil.copyfile(images / SHORT[1], other / SHORT[1])
    with pytest.raises(ReconstructionError, match="1 of its 3 images are not in the folder \\(courtyard_05.jpg\\)"):
        radialinit.incremental_mapping(db, other, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def test_exports():
    for name in ("incremental_mapping", "ReconstructOptions", "reconstruct", "compare", "ReconstructionError"):
        assert name in radialinit.__all__ and hasattr(radialinit, name), name
    assert radialinit.incremental_mapping is api.incremental_mapping
    assert list(inspect.signature(radialinit.incremental_mapping).parameters) == [
        "database_path", "image_path", "output_path", "options"]


def test_two_view_result_repr_is_short():
    n = 5000
    res = radialinit.TwoViewResult(
        success=True, model="f_l", solver="f_l_8pt", method="ransac", lambda1=-0.25, lambda2=-0.25,
        F=np.eye(3), E=None, R=None, t=None, inlier_mask=np.ones(n, dtype=bool), num_inliers=n,
        num_iterations=120, runtime_s=0.5, normalization1=None, normalization2=None, threshold_px=1.0,
        vote_grid=np.linspace(-1, 1, 400), vote_density=np.zeros(400))
    text = repr(res)
    assert len(text) < 300, text
    assert "inlier_mask" not in text and "num_inliers=5000/5000" in text and "lambda1=-0.25" in text


def _public_functions(module):
    return [f for name, f in vars(module).items()
            if inspect.isfunction(f) and not name.startswith("_") and f.__module__ == module.__name__]


@pytest.mark.parametrize("function", [
    *_public_functions(database), api.incremental_mapping, pipeline.reconstruct, pipeline.compare,
], ids=lambda f: f.__name__)
def test_public_functions_document_parameters_and_returns(function):
    doc = inspect.getdoc(function) or ""
    params = [p for p in inspect.signature(function).parameters if p not in ("self",)]
    if params:
        assert "Parameters\n----------" in doc, function.__name__
        for p in params:
            assert p in doc, (function.__name__, p)
    returns = inspect.signature(function).return_annotation
    if returns not in (None, "None", inspect.Signature.empty):
        assert "Returns\n-------" in doc, function.__name__


@pytest.mark.parametrize("module", [api, database, pipeline, radialinit.two_view], ids=lambda m: m.__name__)
def test_docstrings_cite_no_file_outside_the_repository(module):
    text = inspect.getsource(module)
    for name in ("CONVENTIONS.md", "ARCHITECTURE.md", "PYCOLMAP_NOTES.md"):
        assert name not in text, (module.__name__, name)


@pytest.mark.parametrize("field", ["overwrite", "skip_unreadable", "modify_input_database"])
def test_new_options_default_off_and_are_checked(field):
    assert getattr(radialinit.ReconstructOptions(), field) is False
    with pytest.raises(ValueError, match=f"{field} must be True or False"):
        radialinit.ReconstructOptions(**{field: "yes"}).check()
