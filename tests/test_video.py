"""Watching a walk: the public simulate(), the video rendered from a saved log, replay."""

import os

import imageio.v2 as imageio
import numpy as np
import pytest

import hexapod
from hexapod import video
from hexapod.cli import main


@pytest.fixture(scope="module")
def walk(tmp_path_factory):
    out = tmp_path_factory.mktemp("walk")
    r = hexapod.simulate(period=5, terrain="rough", seed=2, seconds=1.2, isolated=True)
    r.save(out)
    return r, out


def test_simulate_is_public_and_isolated(walk):
    r, out = walk
    assert r.log["t"].shape == (60,) and r.walk.terrain.seed == 2
    assert r.metrics["forward_distance_m"] > 0.0
    # the truth the video draws: the six legs' joints and the two body halves
    assert np.isfinite(r.log["skeleton"]).all() and r.log["skeleton"].shape == (60, 6, 4, 3)
    assert np.allclose(r.log["skeleton"][:, :, 3], r.log["feet"])
    hips = r.log["skeleton"][0, :, 0]
    assert (hips[:3, 0] > 0).all() and (hips[3:, 0] < 0).all()  # RF RM RH right (+x)
    assert hips[0, 1] > hips[1, 1] > hips[2, 1]  # front to hind


def test_video_from_the_log(walk, tmp_path):
    r, out = walk
    log, params, terrain, meta = video.load_log(out)
    assert terrain == r.walk.terrain and params == r.walk.params
    a = video.render(log, params, terrain, tmp_path / "a.mp4", fps=10)
    frames = np.array([f for f in imageio.get_reader(a)])
    assert frames.shape == (12, 720, 960, 3)  # 1.2 s in real time at 10 fps
    assert np.abs(frames[0].astype(int) - frames[-1]).mean() > 0.5  # it moves
    b = video.render(log, params, terrain, tmp_path / "b.mp4", fps=10)
    assert np.array_equal(frames, np.array([f for f in imageio.get_reader(b)]))


def test_replay_command_and_gif(walk, tmp_path, capsys):
    _, out = walk
    assert main(["replay", str(out / "log.npz"), "--video", str(tmp_path / "w.gif")]) == 0
    assert capsys.readouterr().out.strip().endswith("w.gif")
    gif = imageio.mimread(tmp_path / "w.gif")
    assert len(gif) == 30
    assert main(["replay", str(tmp_path / "nothing")]) == 2
    assert "no such log" in capsys.readouterr().err


def test_replay_refuses_a_log_without_a_skeleton(walk, tmp_path, capsys):
    r, _ = walk
    log = dict(r.log, skeleton=np.full_like(r.log["skeleton"], np.nan))
    hexapod.Result(r.walk, log, r.metrics).save(tmp_path)
    assert main(["replay", str(tmp_path)]) == 2
    assert "no simulated skeleton" in capsys.readouterr().err


def damaged(path, how):
    """A copy of a good log.npz, damaged one way."""
    data = bytearray(path.read_bytes())
    if how == "truncated":
        return bytes(data[: len(data) // 2])
    if how == "bad crc":
        data[len(data) // 3] ^= 0xFF  # inside a compressed member
        return bytes(data)
    if how == "not a zip":
        return b"\x80\x04\x95 pickled, or anything else" * 10
    if how == "an object array":
        import io

        buf = io.BytesIO()
        np.savez(buf, skeleton=np.array([{"x": 1}], dtype=object), allow_pickle=True)
        return buf.getvalue()
    raise ValueError(how)


@pytest.mark.parametrize("how", ["truncated", "bad crc", "not a zip", "an object array"])
def test_replay_of_a_damaged_log_is_one_line_naming_the_file(walk, tmp_path, capsys, how):
    _, out = walk
    bad = tmp_path / "log.npz"
    bad.write_bytes(damaged(out / "log.npz", how))
    assert main(["replay", str(bad), "--video", str(tmp_path / "w.gif")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(bad) in err and "allow_pickle" not in err, err
    assert not (tmp_path / "w.gif").exists()


def test_replay_of_malformed_settings_is_one_line(walk, tmp_path, capsys):
    r, _ = walk
    log = dict(r.log)
    np.savez(tmp_path / "log.npz", meta='{"walk": {"params": {"no_such_field": 1}}}', **log)
    assert main(["replay", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "malformed" in err, err


@pytest.mark.parametrize(
    "target, says",
    [("missing/w.mp4", "cannot write there"), ("w.avi", ".mp4 or .gif"), ("file/w.mp4", "cannot")],
)
def test_replay_checks_the_video_path_before_rendering(
    walk, tmp_path, capsys, monkeypatch, target, says
):
    _, out = walk
    (tmp_path / "file").write_text("a file, not a directory")
    monkeypatch.setattr(video, "load_log", lambda *a: pytest.fail("the log was read first"))
    assert main(["replay", str(out), "--video", str(tmp_path / target)]) == 2
    err = capsys.readouterr().err
    assert says in err and err.count("\n") == 1, err


def test_an_interrupted_rendering_leaves_the_old_video(walk, tmp_path):
    r, out = walk
    log, params, terrain, _ = video.load_log(out)
    good = video.render(log, params, terrain, tmp_path / "w.gif", fps=5)
    before = good.read_bytes()

    def ctrl_c(done, total):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        video.render(log, params, terrain, tmp_path / "w.gif", fps=5, progress=ctrl_c)
    assert good.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["w.gif"]  # no temporary left


def test_the_video_gets_the_usual_file_mode(walk, tmp_path):
    r, out = walk
    log, params, terrain, _ = video.load_log(out)
    mask = os.umask(0)
    os.umask(mask)
    path = video.render(log, params, terrain, tmp_path / "w.gif", fps=5)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


def test_the_obstacles_near_the_view_are_drawn_and_survive_the_saved_log(tmp_path):
    """A box and a post near the robot are drawn (6 faces, 1 + 8), a far one is not; the
    terrain saved with a walk's log comes back with the same obstacles."""
    from hexapod.sim.terrain import Obstacle, Terrain

    near = (
        Obstacle("box", 0.3, 0.3, 0.1, 0.2, 0.1, 0.5),
        Obstacle("post", -0.3, 0.2, 0.03, 0.03, 0.3, 0),
    )
    far = Obstacle("post", 5.0, 5.0, 0.03, 0.03, 0.3, 0)
    terrain = Terrain(placed=(*near, far))
    faces, shades = video._obstacles_near(terrain, 0.0, 0.0, 0.6)
    assert len(faces) == len(shades) == 6 + 9
    r = hexapod.simulate(period=4, seconds=2.0, terrain=terrain, isolated=False)
    r.save(str(tmp_path))
    _, _, back, _ = video.load_log(str(tmp_path))
    assert back.obstacle_list() == terrain.obstacle_list()
