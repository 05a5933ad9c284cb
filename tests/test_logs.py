"""The MCAP log (hexapod.mcap_log, hexapod.sim.scene; docs/logs.md): a walk's walk.mcap
holds log.npz bit for bit, Foxglove's transforms put the links where the simulation had
them, and the scene holds the ground, obstacles and route."""

import json

import numpy as np
import pytest
from mcap.reader import make_reader

from hexapod.cli import main
from hexapod.mcap_log import McapLog, read_log
from hexapod.params import Params
from hexapod.sim.terrain import Terrain
from hexapod.sim.urdf import HALVES, link_frames, quaternions


@pytest.fixture(scope="module")
def walked(tmp_path_factory):
    """A walk on blocks with a route and obstacles, on a battery, so that every kind of log
    key (the IR sensors, collisions, the pose estimate, the pack) is there."""
    out = tmp_path_factory.mktemp("walk")
    argv = ["walk", "--period", "5", "--seconds", "3", "--terrain", "rough", "--seed", "4"]
    argv += ["--route", "0,1;0.5,1.5", "--obstacles", "3", "--avoid", "--out", str(out), "--json"]
    argv += ["--battery", "--battery-soc", "0.5"]
    assert main(argv) == 0
    return out


def messages(path, topic):
    with open(path, "rb") as f:
        return [
            (m.log_time, json.loads(m.data), s.name)
            for s, _, m in make_reader(f).iter_messages(topics=[topic])
        ]


def test_the_mcap_log_is_log_npz_bit_for_bit(walked):
    npz = np.load(walked / "log.npz")
    log, meta = read_log(str(walked / "walk.mcap"))
    keys = set(npz.files) - {"meta"}
    assert set(log) == keys
    assert {"ir", "ir_true", "collision", "pose", "skeleton", "battery", "servo_reset"} <= keys
    for k in keys:
        a, b = npz[k], log[k]
        assert (a.dtype, a.shape) == (b.dtype, b.shape), k
        assert a.tobytes() == b.tobytes(), k
    assert meta == json.loads(str(npz["meta"]))


def test_non_finite_values_and_every_dtype_come_back_exactly(tmp_path):
    rng = np.random.default_rng(1)
    log = {
        "t": np.arange(5) * 0.02,
        "forces": rng.normal(size=(5, 6)),
        "ir": np.array([[np.nan, np.inf, -np.inf, 0.1, -0.0, 5e-324]] * 5),
        "collision": np.array([True, False, True, False, False]),
        "swing": rng.integers(-128, 127, (5, 6)).astype(np.int8),
        "flags": rng.integers(0, 255, 5).astype(np.uint8),
        "period": np.full(5, 9, np.int32),
        "halves": rng.normal(size=(5, 2, 3, 4)).astype(np.float32),
        "something_new": rng.normal(size=(5, 2)),
    }
    with McapLog(str(tmp_path / "x.mcap"), {"who": "test"}) as m:
        m.write_log(log)
    back, meta = read_log(str(tmp_path / "x.mcap"))
    assert meta == {"who": "test"}
    for k, a in log.items():
        assert back[k].dtype == a.dtype and back[k].tobytes() == a.tobytes(), k
    topics = {t for t, *_ in [(c.topic,) for c in _channels(tmp_path / "x.mcap")]}
    assert {"/step", "/feet", "/ir", "/truth", "/other"} <= topics


def _channels(path):
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    return list(summary.channels.values())


def test_the_transforms_put_the_links_where_the_simulation_had_them(walked):
    npz = np.load(walked / "log.npz")
    tf = messages(walked / "walk.mcap", "/tf")
    assert len(tf) == len(npz["t"]) and {name for *_, name in tf} == {"foxglove.FrameTransforms"}
    par = Params()
    for k in (0, len(tf) // 2, len(tf) - 1):
        t_ns, msg, _ = tf[k]
        assert t_ns == round(npz["t"][k] * 1e9)
        frames = {x["child_frame_id"]: x for x in msg["transforms"]}
        assert frames[HALVES[0]]["parent_frame_id"] == "world"
        # world -> body_front, then the chain: the knees where ODE's FTi hinges were
        p = frames[HALVES[0]]["translation"]
        r = frames[HALVES[0]]["rotation"]
        R = npz["halves"][k, 0, :, :3]
        assert np.allclose([r[c] for c in "xyzw"], quaternions(R)) or np.allclose(
            [-r[c] for c in "xyzw"], quaternions(R)
        )
        origin = np.array([p[c] for c in "xyz"])
        local = link_frames(par, npz["joints_measured"][k])
        for i, leg in enumerate(("RF", "RM", "RH", "LF", "LM", "LH")):
            knee = origin + R @ local[f"{leg}_tibia"][0]
            assert np.abs(knee - npz["skeleton"][k, i, 2]).max() < 1e-4


def test_the_scene_holds_the_ground_the_obstacles_the_route_and_the_robot(walked):
    [(t_ns, scene, name)] = messages(walked / "walk.mcap", "/scene")
    assert (t_ns, name) == (0, "foxglove.SceneUpdate")
    by_id = {e["id"]: e for e in scene["entities"]}
    route = ((0.0, 1.0), (0.5, 1.5))
    terrain = Terrain("rough", 4, obstacles=3, along=route).covering(route)  # as walked
    assert len(by_id["ground"]["cubes"]) == 1 + len(terrain.cells())
    obstacles = by_id["obstacles"]
    assert len(obstacles["cubes"]) + len(obstacles["cylinders"]) == 3
    points = by_id["route"]["lines"][0]["points"]
    assert [(q["x"], q["y"]) for q in points] == [(0.0, 0.0), (0.0, 1.0), (0.5, 1.5)]
    robot = [e for e in by_id.values() if e["id"].startswith("robot/")]
    assert len(robot) == 2 + 6 * 4 and all(e["frame_locked"] for e in robot)


def test_the_metrics_and_the_urdf_travel_with_the_log(walked):
    [(_, metrics, _)] = messages(walked / "walk.mcap", "/metrics")
    on_disk = json.loads((walked / "metrics.json").read_text())
    assert metrics.keys() == on_disk.keys()
    with open(walked / "walk.mcap", "rb") as f:
        [urdf] = list(make_reader(f).iter_attachments())
    assert urdf.name == "robot.urdf" and b"<robot" in urdf.data


def test_every_path_of_the_foxglove_layout_is_in_a_walks_log(walked):
    """docs/foxglove/hexapod-layout.json cannot go stale: each topic and field it plots
    is in walk.mcap."""
    import pathlib

    layout = json.loads(
        (pathlib.Path(__file__).parent.parent / "docs/foxglove/hexapod-layout.json").read_text()
    )
    log, _ = read_log(str(walked / "walk.mcap"))
    with open(walked / "walk.mcap", "rb") as f:
        topics = {c.topic for c in make_reader(f).get_summary().channels.values()}
    seen = 0
    for config in layout["configById"].values():
        for topic in config.get("topics", {}):
            assert topic in topics
            seen += 1
        for p in config.get("paths", []):
            topic, field = p["value"].split(".")
            key, _, index = field.partition("[")
            assert topic in topics and key in log, p["value"]
            if index:
                assert int(index.rstrip("]")) < log[key].shape[1]
            seen += 1
    assert seen >= 20


def test_a_bus_walk_logs_the_bus_too(tmp_path):
    """Over the servo bus: the goal ticks and the simulation's joints on /other, the
    bus's counts in /metrics, and still the log bit for bit."""
    from hexapod.walks import Result, Walk, run_walk

    w = Walk(period=4, seconds=2.5, controller="bus")
    log, metrics = run_walk(w)
    Result(w, log, metrics).save(str(tmp_path))
    back, _ = read_log(str(tmp_path / "walk.mcap"))
    npz = np.load(tmp_path / "log.npz")
    assert {"goals", "joints_sim"} <= set(back)
    for k in set(npz.files) - {"meta"}:
        assert npz[k].tobytes() == back[k].tobytes(), k
    [(_, record, _)] = messages(tmp_path / "walk.mcap", "/metrics")
    assert record["bus"]["frames"] == metrics["bus"]["frames"] > 100
    assert len(messages(tmp_path / "walk.mcap", "/tf")) == len(npz["t"])
