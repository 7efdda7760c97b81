"""radialinit: radial-distortion minimal solvers and a pycolmap plugin that
makes Structure-from-Motion start correctly on fisheye cameras."""

from radialinit import division, solvers, synthetic
from radialinit.two_view import TwoViewResult, estimate_two_view, focal_from_F

__all__ = ["division", "solvers", "synthetic", "TwoViewResult", "estimate_two_view", "focal_from_F"]
__version__ = "0.1.0"
