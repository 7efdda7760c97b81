"""radialinit: radial-distortion minimal solvers and a pycolmap plugin that
makes Structure-from-Motion start correctly on fisheye cameras.

``radialinit.incremental_mapping(database_path, image_path, output_path, options)``
works like ``pycolmap.incremental_mapping`` but starts from our calibrated
cameras and initial pair; ``radialinit.reconstruct`` / ``radialinit.compare``
are the ``radialinit`` command's two runs; ``ReconstructOptions`` configures
all three.
"""

from radialinit import division, solvers, synthetic
from radialinit.api import incremental_mapping
from radialinit.database import FeatureOptions
from radialinit.errors import ReconstructionError
from radialinit.pipeline import ReconstructOptions, compare, reconstruct
from radialinit.two_view import TwoViewResult, estimate_two_view, focal_from_F

__all__ = ["division", "solvers", "synthetic", "TwoViewResult", "estimate_two_view", "focal_from_F",
           "incremental_mapping", "ReconstructOptions", "FeatureOptions", "ReconstructionError", "reconstruct", "compare"]
__version__ = "0.1.0"
