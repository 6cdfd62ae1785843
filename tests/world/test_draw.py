"""Map drawings: labels placed clear of each other and of the region names."""

import itertools

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from shapely.geometry import Polygon

from vrpc.world.draw import draw_map, place_labels
from vrpc.world.objects import ObjectInstance, PersonShape, StaticMotion
from vrpc.world.worldmap import WorldMap


def test_object_labels_do_not_cover_region_names_or_each_other():
    room = Polygon([(0, 0), (4, 0), (4, 3), (0, 3)])
    world = WorldMap((4.0, 3.0), regions={"Ward": room})
    c = room.representative_point()
    # three people crowded on the region's name
    objects = [ObjectInstance(f"person_{k}", "doctor", PersonShape(), "standing",
                              (c.x + 0.15 * k, c.y - 0.3), StaticMotion()) for k in range(3)]
    fig, ax = plt.subplots(figsize=(4, 3), dpi=100)
    movable, fixed = draw_map(ax, world, objects=objects)
    fig.tight_layout()
    place_labels(ax, movable, fixed)
    r = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(r) for t in [*movable, *fixed]]
    plt.close(fig)
    assert len(movable) == 3 and len(fixed) == 1
    for a, b in itertools.combinations(boxes, 2):
        assert not a.overlaps(b)


def test_contact_sheets_of_generated_worlds_and_of_a_suites_failures(tmp_path):
    from vrpc.bench.gallery import save_gallery
    from vrpc.world.procedural import generate_world
    from vrpc.world.procedural_sheet import save_sheet

    sheet = save_sheet(tmp_path / "sheet.png", [generate_world(s) for s in (0, 1, 2)], cols=2)
    assert sheet.read_bytes()[:4] == b"\x89PNG"
    failed = {"success": False, "executive": "vrpc", "seed": 4, "world_seed": 4,
              "family": None, "infeasible": False, "sim_time_s": 12.0,
              "failure": {"kind": "stuck", "subtask": "can"},
              "trajectory": [[1.0, 1.0], [2.0, 1.5]]}
    files = save_gallery(tmp_path / "gallery", [failed, {**failed, "success": True, "seed": 5}])
    assert [f.name for f in files] == ["vrpc_4.png", "failures.png"]
    assert all(f.read_bytes()[:4] == b"\x89PNG" for f in files)
