"""The ``radialinit`` command.

``radialinit reconstruct IMAGE_DIR OUTPUT_DIR`` builds a sparse model that
starts from our radial-distortion two-view estimate; ``radialinit compare``
runs it beside both COLMAP baselines and writes an HTML report.

Failures the user can fix end with a non-zero status and a one-line reason on
stderr (``--debug`` shows the traceback). SIGINT / SIGTERM stop the run at
once: the images and any given database are untouched, OUTPUT_DIR keeps its
``INCOMPLETE`` marker, and a rerun restarts cleanly.
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
import threading
from pathlib import Path

from tqdm.contrib.logging import logging_redirect_tqdm

log = logging.getLogger("radialinit")

EXIT_FAILURE = 1


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("image_dir", metavar="IMAGE_DIR", type=Path,
                   help="folder of images (searched recursively); never modified")
    p.add_argument("output_dir", metavar="OUTPUT_DIR", type=Path,
                   help="where to write the results (created if missing; written atomically)")
    p.add_argument("--camera-mode", choices=["single", "per-folder", "per-image"], default="single",
                   help="one camera for all images (default), one per sub-folder, or one per image")
    p.add_argument("--database", type=Path, metavar="PATH",
                   help="an existing COLMAP database of the images in IMAGE_DIR to start from: its features "
                        "and matches are reused (matched first if it has none) and its images regrouped into "
                        "cameras as --camera-mode says; it is copied into OUTPUT_DIR and never modified")
    p.add_argument("--focal-prior", type=float, metavar="PX",
                   help="known focal length in pixels: estimate E + lambda instead of F + lambda")
    p.add_argument("--threads", type=int, default=-1, metavar="N",
                   help="number of threads (default: all cores)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="random seed (default 0)")
    p.add_argument("--refine-principal-point", action=argparse.BooleanOptionalAction, default=None,
                   help="our start, for every camera whose image circle did not give its principal point: "
                        "always free it in the final refinement (--refine-principal-point) or never "
                        "(--no-refine-principal-point); by default it is freed and kept only where the data "
                        "determines it (a shift of at least 3 standard deviations and a 0.5 %% lower mean "
                        "reprojection error); with --final-model, the upgraded cameras' principal points, from an "
                        "image circle too, are tested the same way on held-out points, unless "
                        "--no-refine-principal-point")
    p.add_argument("--robust-refinement", action=argparse.BooleanOptionalAction, default=None,
                   help="our start: end the global refinement with a Cauchy loss at the residuals' scale always "
                        "(--robust-refinement) or never (--no-robust-refinement); by default only where at "
                        "least 1 %% of the points lie beyond COLMAP's filter bound at a robust optimum (a "
                        "coherent minority of wrong tracks, such as a moving hand's); with --final-model, also "
                        "by default where every camera is upgraded")
    p.add_argument("--final-model", default="SIMPLE_DIVISION", metavar="MODEL",
                   help="our start: the model of the final cameras, upgraded from the calibrated division camera "
                        "after mapping: SIMPLE_DIVISION (default), DIVISION, SIMPLE_FISHEYE, FISHEYE, OPENCV_FISHEYE, "
                        "RAD_TAN_THIN_PRISM_FISHEYE, or auto (chosen per camera by held-out observations)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an earlier run in OUTPUT_DIR (refused otherwise; a folder marked INCOMPLETE "
                        "by an interrupted run is always replaced)")
    p.add_argument("--skip-unreadable", action="store_true",
                   help="skip images that cannot be read, with a warning each, instead of stopping")
    m = p.add_argument_group("features and matching", "SIFT extraction and pycolmap's matchers; a --database "
                             "keeps its own features and matches")
    m.add_argument("--matcher", choices=["exhaustive", "sequential", "vocabtree", "spatial"], default="exhaustive",
                   help="which pairs are matched: every pair (default); each image with its next ones in the "
                        "order of the image names (video; with --camera-mode per-folder, the frames of each "
                        "folder in name order); the most similar images under a vocabulary tree (needs "
                        "--vocab-tree); the nearest images by GPS / pose prior (needs position priors)")
    m.add_argument("--sequential-overlap", type=int, metavar="N",
                   help="--matcher sequential: match image i with i+1, i+2, i+4, ..., i+2^(N-1) "
                        "(pycolmap's quadratic overlap; default N = 10, pycolmap's)")
    m.add_argument("--loop-detection", action="store_true",
                   help="--matcher sequential: also match every 10th image with its most similar images "
                        "(needs --vocab-tree)")
    m.add_argument("--vocab-tree", type=Path, metavar="PATH",
                   help="a COLMAP vocabulary tree file, for --matcher vocabtree and --loop-detection")
    m.add_argument("--gpu", action="store_true",
                   help="extract and match on the GPU (needs a pycolmap built with CUDA; refused otherwise)")
    m.add_argument("--max-image-size", type=int, metavar="PX",
                   help="scale images down to at most PX pixels on their longer side for SIFT (default 3200)")
    m.add_argument("--max-num-features", type=int, metavar="N",
                   help="at most N SIFT features per image (default 8192)")
    loud = p.add_mutually_exclusive_group()
    loud.add_argument("--verbose", "-v", action="store_true", help="more messages, including COLMAP's own log")
    loud.add_argument("--quiet", "-q", action="store_true", help="warnings and errors only, no progress bars")
    p.add_argument("--debug", action="store_true", help="show the full traceback on errors")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="radialinit",
        description="Structure-from-motion for fisheye cameras that starts right: a radial-distortion "
                    "two-view estimate (division model) seeds COLMAP's incremental mapping.",
    )
    parser.add_argument("--version", action="version", version=_version())
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    rec = sub.add_parser(
        "reconstruct", help="build a sparse model (OUTPUT_DIR/sparse/0, summary.json)",
        description="Extract and match SIFT features, estimate the first image pair with the division model "
                    "(lambda, focal, relative pose), re-verify every pair with that camera, and run COLMAP's "
                    "incremental mapping from it. Writes OUTPUT_DIR/database.db, OUTPUT_DIR/sparse/<i>/ "
                    "(COLMAP binary, largest model first) and OUTPUT_DIR/summary.json.",
    )
    _add_common(rec)
    rec.add_argument("--init", choices=["radial", "colmap", "colmap-division"], default="radial",
                     help="radial: our estimate (default); colmap: COLMAP's default (SIMPLE_RADIAL, no lambda); "
                          "colmap-division: COLMAP with SIMPLE_DIVISION from k = 0, no lambda estimate")
    rec.set_defaults(run=_run_reconstruct)

    cmp_ = sub.add_parser(
        "compare", help="run radial, colmap and colmap-division on the same features; write report.html",
        description="Run all three initialisations on the same features and write OUTPUT_DIR/<method>/..., "
                    "OUTPUT_DIR/report.html (self-contained) and OUTPUT_DIR/report.json.",
    )
    _add_common(cmp_)
    cmp_.add_argument("--ground-truth", type=Path, metavar="DIR",
                      help="COLMAP model of the true cameras and poses (cameras/images .txt or .bin), "
                           "to measure pose and calibration errors")
    cmp_.set_defaults(run=_run_compare)
    return parser


def _features(args):
    from radialinit.database import FeatureOptions

    return FeatureOptions(matcher=args.matcher, sequential_overlap=args.sequential_overlap,
                          loop_detection=args.loop_detection, vocab_tree=args.vocab_tree, gpu=args.gpu,
                          max_image_size=args.max_image_size, max_num_features=args.max_num_features)


def _options(args, init: str = "radial"):
    from radialinit.pipeline import ReconstructOptions

    return ReconstructOptions(
        init=init,
        camera_mode=args.camera_mode,
        focal_prior=args.focal_prior,
        num_threads=args.threads,
        seed=args.seed,
        refine_principal_point=args.refine_principal_point,
        robust_refinement=args.robust_refinement,
        final_model=args.final_model,
        show_progress=not args.quiet,
        overwrite=args.overwrite,
        skip_unreadable=args.skip_unreadable,
        features=_features(args),
    )


def _run_reconstruct(args, token) -> None:
    from radialinit.pipeline import reconstruct

    s = reconstruct(args.image_dir, args.output_dir, _options(args, args.init), args.database, token)
    log.info(
        "%s: %d/%d images registered, %d points, %.3f px mean reprojection error, %.1f s -> %s",
        args.init, s["num_registered_images"], s["num_images"], s["num_points3D"],
        s["mean_reprojection_error_px"], s["runtime_s"], args.output_dir,
    )
    if s["init"].get("fallback"):
        log.warning("used COLMAP's default initialisation: %s", s["init"]["fallback"])
    for line in camera_lines(s["cameras"], Path(args.output_dir) / "database.db"):
        log.info("%s", line)


def _param_names(cam: dict) -> list[str]:
    import pycolmap

    probe = pycolmap.Camera(model=cam["model"], width=cam["width"], height=cam["height"])
    return [n.strip() for n in probe.params_info.split(",")]


def describe_camera(cam: dict) -> str:
    """One camera of ``summary.json`` for a person: model, focal, principal
    point, distortion and, for the division models, lambda_n
    (``k (s / f)²``, ``s = max(w, h) / 2``)."""
    params = cam["params"]
    values = dict(params) if isinstance(params, dict) else dict(zip(_param_names(cam), params))
    parts = []
    if "f" in values:
        parts.append(f"f {values['f']:.1f} px")
    elif "fx" in values and "fy" in values:
        parts.append(f"fx {values['fx']:.1f} px, fy {values['fy']:.1f} px")
    if "cx" in values and "cy" in values:
        parts.append(f"principal point ({values['cx']:.1f}, {values['cy']:.1f})")
    rest = [n for n in values if n not in ("f", "fx", "fy", "cx", "cy")]
    parts += [f"{n} {values[n]:.4f}" for n in rest]
    if cam["model"] in ("SIMPLE_DIVISION", "DIVISION") and "k" in values:
        f = values.get("f") or (values["fx"] * values["fy"]) ** 0.5
        s = max(cam["width"], cam["height"]) / 2.0
        parts.append(f"lambda_n {values['k'] * (s / f) ** 2:.4f}")
    return f"{cam['model']} {cam['width']}x{cam['height']}: " + ", ".join(parts)


def camera_lines(cameras: list, database=None) -> list[str]:
    """A line per camera (:func:`describe_camera`), each naming its images
    from ``database`` if given."""
    images: dict[int, list[str]] = {}
    if database is not None and Path(database).is_file():
        from radialinit.database import inspect_database

        try:
            for name, cid in inspect_database(database).images.values():
                images.setdefault(cid, []).append(name)
        except Exception:  # the names are a courtesy; the camera line is the result
            images = {}
    lines = []
    for cam in cameras:
        names = sorted(images.get(cam["camera_id"], []))
        if len(names) == 1:
            who = f" ({names[0]})"
        elif names:
            who = f" ({len(names)} images: {names[0]} … {names[-1]})"
        else:
            who = ""
        lines.append(f"camera {cam['camera_id']}{who}: {describe_camera(cam)}")
    return lines


def _run_compare(args, token) -> None:
    from radialinit.pipeline import compare

    rep = compare(args.image_dir, args.output_dir, _options(args), args.ground_truth, args.database, token)
    for name, row in rep["methods"].items():
        log.info("%-16s %d/%d registered, %.3f px", name, row["num_registered_images"], row["num_images"],
                 row["mean_reprojection_error_px"] or float("nan"))
    log.info("report: %s", Path(args.output_dir) / "report.html")


def _setup_logging(args) -> None:
    from radialinit.database import quiet_colmap

    level = logging.WARNING if args.quiet else logging.DEBUG if args.verbose else logging.INFO
    logging.basicConfig(level=level, format="%(levelname)s: %(message)s" if args.verbose else "%(message)s")
    logging.getLogger("radialinit").setLevel(level)
    quiet_colmap(verbose=args.verbose)


def _validate(args) -> str | None:
    if args.threads == 0 or args.threads < -1:
        return f"--threads must be a positive integer or -1, got {args.threads}"
    if args.seed < 0:
        return f"--seed must be non-negative, got {args.seed}"
    if args.focal_prior is not None and not (args.focal_prior > 0 and args.focal_prior < float("inf")):
        return f"--focal-prior must be a positive number of pixels, got {args.focal_prior}"
    try:
        _features(args).check()
    except ValueError as e:
        return str(e)
    return None


def _run_in_worker(fn, *args):
    """Run ``fn`` in a worker thread so that SIGINT / SIGTERM reach the main
    thread while COLMAP computes; re-raise the worker's exception here."""
    outcome = {}

    def target():
        try:
            outcome["value"] = fn(*args)
        except BaseException as e:  # handed to the main thread
            outcome["error"] = e

    worker = threading.Thread(target=target, name="radialinit-worker", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(0.1)
    if "error" in outcome:
        raise outcome["error"]
    return outcome.get("value")


class _Interrupted(Exception):
    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _raise_interrupted(signum, frame):
    raise _Interrupted(signum)


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    problem = _validate(args)
    if problem:
        parser.error(problem)
    _setup_logging(args)

    import pycolmap

    from radialinit.errors import ReconstructionError

    token = pycolmap.CancellationToken()
    previous = {s: signal.signal(s, _raise_interrupted) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        with logging_redirect_tqdm():
            _run_in_worker(args.run, args, token)
    except _Interrupted as e:
        token.cancel()
        print(f"radialinit: interrupted ({e}); {args.output_dir} is marked INCOMPLETE, "
              "the input is untouched; rerun to restart", file=sys.stderr, flush=True)
        logging.shutdown()
        # The COLMAP call in the worker cannot be joined promptly; leave at once.
        os._exit(128 + e.signum)
    except (ReconstructionError, ValueError, OSError) as e:
        if args.debug:
            raise
        print(f"radialinit: error: {_one_line(e)}", file=sys.stderr)
        return EXIT_FAILURE
    except Exception as e:  # an unexpected failure: still one line unless --debug
        if args.debug:
            raise
        print(f"radialinit: error: {type(e).__name__}: {_one_line(e)} (rerun with --debug for details)",
              file=sys.stderr)
        return EXIT_FAILURE
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
    return 0


def _one_line(e: BaseException) -> str:
    if isinstance(e, OSError) and e.strerror:
        where = f"{e.filename}" + (f" -> {e.filename2}" if e.filename2 else "") if e.filename else ""
        return f"{where}: {e.strerror}" if where else e.strerror
    return " ".join(str(e).split()) or type(e).__name__


def _version() -> str:
    from radialinit import __version__

    try:
        from importlib.metadata import version

        colmap = version("pycolmap")
    except Exception:
        colmap = "unknown"
    return f"radialinit {__version__} (pycolmap {colmap})"


if __name__ == "__main__":
    sys.exit(main())
