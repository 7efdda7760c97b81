"""The rendered room (``example_data/room_division``): its true camera, and a
database of some of its images verified with that camera."""

from pathlib import Path

import pycolmap

from radialinit.database import extract_and_match, reverify_pairs, write_cameras

ROOM = Path(__file__).resolve().parents[1] / "example_data" / "room_division"


def room_camera() -> pycolmap.Camera:
    """The room's exact division camera (camera id 1)."""
    cam = pycolmap.Camera(model="SIMPLE_DIVISION", width=640, height=480, params=[300.0, 320.0, 240.0, -0.36])
    cam.camera_id = 1
    return cam


def verified_room_database(db, names, num_threads: int):
    """``names`` extracted and matched into ``db``, every pair re-verified with
    the true camera and given its relative pose. Returns the camera."""
    extract_and_match(db, ROOM / "images", names, num_threads=num_threads)
    cam = room_camera()
    write_cameras(db, [cam])
    reverify_pairs(db, num_threads, compute_relative_pose=True)
    return cam
