"""Worlds, ticks and the live loop through Python: the same values as the command line."""

import math

import numpy as np
import pytest

import stam
from conftest import REPO, WORLDS, cli_json, cli_json_lines, play_ticks

# `World.run` takes one robot (test_a_team_world_runs_live_only); `Live` takes every world.
TEAMS = {"team.ron"}
BUNDLED = sorted(p.name for p in WORLDS.glob("*.ron") if p.name not in TEAMS)
EVERY = sorted(p.name for p in WORLDS.glob("*.ron"))

# Wall-clock fields: the only ones two runs of one tick may disagree on.
TIMES = {"ms", "stages_ms"}


def without_times(v):
    """A record without its wall-clock fields; the driven robot's pose rounded to 1e-9 (the
    command line and the extension may be built at other optimisation levels, which can round
    a heading in the last bit)."""
    if isinstance(v, dict):
        return {
            k: (tuple(round(r[c], 9) for c in ("x", "y", "heading")) if k == "robot" else without_times(r))
            for k, r in v.items()
            if k not in TIMES
        }
    if isinstance(v, list):
        return [without_times(x) for x in v]
    return v


@pytest.mark.parametrize("name", BUNDLED)
def test_run_equals_the_cli_value_for_value(name):
    path = WORLDS / name
    world = stam.World.load(path)
    cli = cli_json("run", str(path))
    for i, want in enumerate(cli["runs"]):
        got = world.run(space=i).to_dict()
        assert without_times(got) == without_times(want), f"{name}, space {i}"
    # Every space, as `stam compare` reports it.
    compare = cli_json("compare", str(path))
    for i, want in enumerate(compare["runs"]):
        assert without_times(world.run(space=i).to_dict()) == without_times(want)


@pytest.mark.parametrize("name", EVERY)
def test_live_equals_stam_play_tick_for_tick(name):
    path = WORLDS / name
    world = stam.World.load(path)
    start = world.time
    lines = play_ticks(str(path), "--to", str(start + 4.0), "--rate", "5")
    live = stam.Live(world, rate=5.0)
    for want in lines:
        got = live.tick()
        assert without_times(got) == without_times(want), f"t = {want['t']}"
    assert live.ticks == len(lines) == 21
    if name in TEAMS:
        return
    # Without a horizon, as `stam play --horizon 0`.
    lines = play_ticks(str(path), "--to", str(start + 4.0), "--rate", "5", "--horizon", "0")
    live = stam.Live(world, rate=5.0, horizon=0.0)
    for want in lines:
        assert without_times(live.tick()) == without_times(want), f"t = {want['t']}"
    # A fixed robot: β the longest lasting, as `stam play --robot fixed`.
    lines = play_ticks(str(path), "--to", str(start + 4.0), "--rate", "5", "--robot", "fixed")
    live = stam.Live(world, rate=5.0, robot="fixed")
    for want in lines:
        assert without_times(live.tick()) == without_times(want), f"t = {want['t']}"


def test_run_result_arrays_and_goal():
    world = stam.World.load(WORLDS / "apartment.ron")
    r = world.run()
    g = r.goal
    assert g is not None and r.reason is None
    assert set(g) >= {"x", "y", "heading", "gain", "likelihood", "area"}
    assert r.path.dtype == np.float64 and r.path.shape[1] == 2
    assert r.path_areas.dtype == np.int64 and len(r.path_areas) == len(r.path)
    # The path ends at β's area, whose centre is β's position.
    assert r.path_areas[-1] == g["area"]
    assert np.allclose(r.path[-1], (g["x"], g["y"]))
    shape = r.maps["composed"].shape
    assert len(shape) == 2 and shape[0] * shape[1] == world.spaces[0][2]
    for name, m in r.maps.items():
        assert m.dtype == np.float32 and m.shape == shape, name
    assert set(r.maps) >= {"composed", "gain", "cost"}
    assert r.resolution > 0 and len(r.origin) == 3
    # Row 0 at the bottom: β's cell, found from its metres, holds β's likelihood.
    res, (ox, oy, _) = r.resolution, r.origin
    i, j = int((g["x"] - ox) / res), int((g["y"] - oy) / res)
    assert math.isclose(r.maps["composed"][j, i], g["likelihood"], rel_tol=1e-6)
    # A graph's maps are one value per place.
    rg = world.run(space=1)
    n = world.spaces[1][2]
    assert rg.maps["composed"].shape == (n,) and rg.positions.shape == (n, 2)
    assert rg.resolution is None


def test_a_numpy_grid_replaces_the_map():
    world = stam.World.load(WORLDS / "apartment.ron")
    # The apartment's floor as an open 12 m × 8 m room at 10 cm, walled all round, with a
    # wall across the top metre: cells of rows ≥ 70 (y ≥ 7 m) are occupied.
    occ = np.zeros((80, 120), dtype=np.int8)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = 100
    occ[70:, :] = 100
    grid = stam.Grid(occ, resolution=0.1)
    assert grid.shape == (80, 120) and np.array_equal(grid.occupancy, occ)
    w2 = world.with_grid(grid)
    assert w2.spaces == [("grid", "grid", 9600)]
    r = w2.run()
    cost = r.maps["cost"]
    assert (cost[75, :] == 1.0).all(), "the wall at the top rows is lethal"
    assert (r.maps["composed"][75, :] == 0.0).all()
    assert r.goal is not None and r.goal["y"] < 7.0
    # A grid from a grey image (row 0 at the top): the same map flipped.
    img = np.where(np.flipud(occ) == 100, 0, 254).astype(np.uint8)
    g2 = stam.Grid.from_image(img, resolution=0.1)
    assert np.array_equal(g2.occupancy, occ)


def test_live_takes_people_from_elsewhere():
    world = stam.World.load(WORLDS / "apartment.ron")
    live = stam.Live(world, rate=10.0, robot="fixed")
    first = live.tick(maps=True)
    assert first["goal"] is not None
    assert first["maps"]["composed"].dtype == np.float32
    # Alice, reported somewhere else, walking along +x: the goal follows her there.
    for k in range(5):
        x = 6.5 + 0.1 * k
        t = live.tick(people={"alice": (x, 2.6, 0.0, 1.0, 0.0)})
    g = t["goal"]
    d = math.hypot(g["x"] - 6.9, g["y"] - 2.6)
    assert 1.0 <= d <= 2.3, (g, d)
    assert g["x"] < 6.9, "behind her"
    assert math.hypot(g["x"] - first["goal"]["x"], g["y"] - first["goal"]["y"]) > 1.0
    # A person the world does not know joins the state; the tick still runs.
    t = live.tick(people={"alice": (7.0, 2.6, 0.0), "zoe": (6.0, 3.5, 1.0, 0.0, 0.0)})
    assert t["tasks"] == ["follow-alice"]
    assert live.robot == world.robot, "a fixed robot stays"


def test_tasks_and_entities_are_listed():
    world = stam.World.load(WORLDS / "hospital.ron")
    tasks = world.tasks
    assert [t["id"] for t in tasks] == ["follow-nurse"]
    later = world.at(40.0)
    assert [t["id"] for t in later.tasks] == ["approach-patient"]
    ids = {e["id"] for e in world.entities}
    assert {"nurse", "patient"} <= ids
    assert "World('hospital'" in repr(world)


def test_bad_worlds_raise_with_file_line_and_column():
    bad = REPO / "tests" / "bad-worlds"
    with pytest.raises(stam.FileFormatError) as e:
        stam.World.load(bad / "syntax-error.ron")
    assert e.value.file.endswith("syntax-error.ron")
    assert e.value.line > 0 and e.value.column > 0
    assert isinstance(e.value, ValueError)
    with pytest.raises(stam.FileFormatError) as e:
        stam.World.load(bad / "robot-in-wall.ron")
    assert "wall" in str(e.value) or "occupied" in str(e.value)
    with pytest.raises(stam.FileFormatError):
        stam.World.load(REPO / "no-such-world.ron")


def test_a_team_world_runs_live_only():
    world = stam.World.load(WORLDS / "team.ron")
    with pytest.raises(ValueError, match="team of 3 robots.*stam play"):
        world.run()
    live = stam.Live(world, rate=5.0)
    first = live.tick()
    assert first["schema"] == 1 and [r["id"] for r in first["robots"]] == ["r1", "r2", "r3"]
    assert len(live.robots) == 3
    with pytest.raises(ValueError, match="no robot pose"):
        live.tick(robot=(1.0, 1.0, 0.0))


@pytest.mark.parametrize("name", ["apartment.ron", "office.ron", "aruba.ron", "hospital.ron"])
def test_people_fed_from_outside_give_stam_plays_goals(name):
    """The world's people at rest, fed every tick through `people=` as a tracker would report
    them, replace the world's and leave β as `stam play` has it: one world-state source."""
    path = WORLDS / name
    world = stam.World.load(path)
    people = {
        e["id"]: (e["x"], e["y"], e["heading"], e["vx"], e["vy"])
        for e in world.entities
        if e["kind"] == "person"
    }
    lines = play_ticks(str(path), "--to", str(world.time + 3.0), "--rate", "10")
    live = stam.Live(world, rate=10.0)
    for want in lines:
        got = live.tick(people=people)
        assert without_times(got) == without_times(want), f"{name}, t = {want['t']}"


def close(a, b):
    """Equal records, numbers within 1e-9 (sums over a driven robot's poses may round apart
    between builds of other optimisation levels)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(close(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(close(x, y) for x, y in zip(a, b))
    if isinstance(a, float) or isinstance(b, float):
        return isinstance(a, (int, float)) and isinstance(b, (int, float)) and math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)
    return a == b


@pytest.mark.parametrize("name", ["apartment.ron", "team.ron"])
def test_the_run_summary_and_its_social_metrics_equal_stam_plays(name):
    path = WORLDS / name
    world = stam.World.load(path)
    lines = cli_json_lines("play", str(path), "--to", str(world.time + 2.0), "--rate", "10")
    live = stam.Live(world, rate=10.0)
    for _ in lines[:-1]:
        live.tick()
    want, got = lines[-1]["summary"], live.summary
    assert close(got, want), (got, want)
    one = got["robots"][0]["figures"] if name in TEAMS else got
    for key in ("intimate_space_intrusions", "personal_space_intrusions", "social_space_intrusions",
                "minimum_distance_to_people", "avg_closest_person", "time_not_moving", "path_length",
                "cumulative_heading_changes"):
        assert key in one, key
    assert 0.0 <= one["intimate_space_intrusions"] + one["personal_space_intrusions"] + one["social_space_intrusions"] <= 100.0
