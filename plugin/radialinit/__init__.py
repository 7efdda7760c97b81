"""radialinit: radial-distortion minimal solvers and a pycolmap plugin that
makes Structure-from-Motion start correctly on fisheye cameras."""

from radialinit import division, solvers, synthetic

__all__ = ["division", "solvers", "synthetic"]
__version__ = "0.1.0"
