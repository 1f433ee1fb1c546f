"""formica.Simulation: its arrays (shapes, dtypes, units), its metrics and
hash against the command line's, parameters by dotted key, drives, paints
and links, and the GIL released while it steps."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import formica
from conftest import cli_metrics, run_cli


def test_the_readme_line_gives_the_hash_of_formica_run(cli, tmp_path):
    s = formica.Simulation("worlds/test11.toml")
    s.step(12000)
    expected = cli_metrics(cli, tmp_path, "worlds/test11.toml")
    assert s.metrics()["trajectory_hash"] == expected["trajectory_hash"]
    assert s.trajectory_hash == expected["trajectory_hash"]
    assert s.metrics() == expected


def test_arrays_have_the_shapes_dtypes_and_units_documented():
    s = formica.Simulation("worlds/test8.toml")
    n = s.robots
    assert n == 4
    for name in ("positions", "velocities"):
        a = getattr(s, name)
        assert a.shape == (n + 1, 2) and a.dtype == np.float64 and a.flags.c_contiguous, name
    assert s.headings.shape == (n + 1,) and s.headings.dtype == np.float64
    p0 = s.positions
    s.step(1)
    p1, v1 = s.positions, s.velocities
    # Semi-implicit Euler: a step moves each centre by its new velocity × dt,
    # so positions are metres and velocities m/s.
    assert np.allclose((p1[1:] - p0[1:]) / s.dt, v1[1:], rtol=1e-9, atol=1e-12)
    assert s.time == pytest.approx(s.dt) and s.steps == 1
    w, h = s.world_size
    assert np.all((p1[:, 0] >= 0) & (p1[:, 0] <= w) & (p1[:, 1] >= 0) & (p1[:, 1] <= h))
    s.step(99)
    t = s.trajectory
    assert t.shape == (101, n + 1, 3) and t.dtype == np.float64
    assert np.array_equal(t[-1, :, :2], s.positions)
    assert np.array_equal(t[0, :, :2], p0)


def test_forces_are_the_terms_of_the_last_step_in_newtons():
    # Tracking off: every robot's attraction point is the leader itself.
    s = formica.Simulation("worlds/test8.toml", tracking__mode="off")
    f = s.forces()
    assert set(f) == {"attraction", "links", "repulsion", "dissipation", "noise", "law", "safety", "total", "control"}
    # Before the first step only the sensors have read (at the start).
    assert all(np.count_nonzero(v) == 0 for k, v in f.items() if k != "repulsion")
    s.step(49)
    before, v = s.positions, s.velocities
    s.step(1)
    f = s.forces()
    for name, term in f.items():
        assert term.shape == (4, 2) and term.dtype == np.float64, name
    # Dissipation is −κ q̇ (kg/s × m/s = N), of the velocity the step began with.
    kappa = s.get("robot.kappa")
    assert np.allclose(f["dissipation"], -kappa * v[1:], rtol=1e-12, atol=0)
    # The one-way link of the log potential: f = ξ(q² − d0³/q) towards the
    # leader where it stands in the step (it moves first).
    xi, d0 = s.get("potential.leader.xi"), s.get("potential.leader.d0")
    d = s.positions[0] - before[1:]
    q = np.linalg.norm(d, axis=1, keepdims=True)
    assert np.allclose(f["attraction"], xi * (q**2 - d0**3 / q) * d / q, rtol=1e-9)
    # The control force is the total clamped to f_max.
    f_max = s.get("robot.f_max")
    assert np.all(np.linalg.norm(f["control"], axis=1) <= f_max * (1 + 1e-12))
    norm = np.linalg.norm(f["total"], axis=1, keepdims=True)
    clamped = f["total"] * np.minimum(1.0, f_max / np.maximum(norm, 1e-300))
    assert np.allclose(f["control"], clamped, rtol=1e-9, atol=1e-12)


def test_sensors_read_metres_within_the_range():
    s = formica.Simulation("worlds/test11.toml")
    s.step(10)
    d, hit, bearings = s.sensors()
    rays = bearings.shape[0]
    assert d.shape == (s.robots, rays) and hit.shape == (s.robots, rays) and hit.dtype == np.bool_
    reach = s.get("obstacles.sensor_range")
    assert np.all((d >= 0) & (d <= reach))
    assert np.all(d[~hit] == reach), "a miss reads the range"
    assert np.all(d[hit] < reach) and hit.any(), "Test 11's robots start by walls"
    assert np.allclose(np.degrees(bearings), s.get("obstacles.sensor_angles_deg"))


def test_the_figure_is_an_rgb_image_of_the_world():
    s = formica.Simulation("worlds/test11.toml")
    s.step(200)
    img = s.image()
    assert img.ndim == 3 and img.shape[2] == 3 and img.dtype == np.uint8
    colours = {tuple(c) for c in img.reshape(-1, 3)[:: max(1, img.size // 30000)]}
    assert (0, 0, 0) in colours or any(max(c) < 40 for c in colours), "obstacles are dark"
    assert len(colours) > 10


def test_parameters_are_set_and_read_by_their_dotted_keys():
    s = formica.Simulation("worlds/test8.toml", potential__leader__xi=0.25)
    assert s.get("potential.leader.xi") == 0.25
    s.set("potential.vehicle.xi", 2)
    assert s.get("potential.vehicle.xi") == 2.0
    s.set("tracking.mode", "v3")
    assert s.get("tracking.mode") == "v3"
    assert s.parameters()["potential"]["vehicle"]["xi"] == 2.0
    with pytest.raises(formica.SettingError) as e:
        s.set("potential.leader.zeta", 1.0)
    assert e.value.key == "potential.leader.zeta" and "xi" in str(e.value)
    with pytest.raises(formica.SettingError):
        s.set("tracking.mode", "v9")
    with pytest.raises(formica.SettingError):
        s.set("robot.f_max", -1.0)
    with pytest.raises(formica.SettingError):
        formica.Simulation("worlds/test8.toml", **{"potential.leader.d0": "far"})


def test_a_run_from_python_is_a_link_the_cli_replays_bit_for_bit(cli):
    s = formica.Simulation("worlds/test8.toml")
    s.step(100)
    s.drive(1.5, -0.5)
    s.step(100)
    s.paint(30.0, 20.0, 1.0, brush="obstacle")
    s.set("potential.leader.xi", 0.7)
    s.step(100)
    s.resume_route()
    s.step(100)
    link = s.save_link()
    again = formica.Simulation.from_link(link)
    again.step(400)
    assert again.trajectory_hash == s.trajectory_hash
    whole = formica.Simulation(f"https://example.invalid/#s={link}")
    whole.step(400)
    assert whole.trajectory_hash == s.trajectory_hash
    done = run_cli(cli, "run", "--url", link)
    assert done.returncode == 0, done.stderr
    assert s.trajectory_hash in done.stdout
    # A snapshot link goes on from its step without the past.
    snap = formica.Simulation.from_link(s.snapshot_link())
    assert snap.steps == 400


def test_painting_bodies_restarts_and_obstacles_do_not():
    s = formica.Simulation("worlds/test8.toml")
    s.step(20)
    s.paint(5.0, 5.0, 0.5, brush="obstacle")
    assert s.steps == 20
    n = s.robots
    w, h = s.world_size
    s.paint(w * 0.5, h * 0.9, brush="robot")
    assert s.steps == 0 and s.robots == n + 1
    assert s.trajectory.shape[0] == 1
    with pytest.raises(formica.EditError):
        s.paint(1.0, 1.0, brush="spray")
    with pytest.raises(formica.EditError):
        s.drive(float("nan"), 0.0)


def test_bad_input_raises_the_named_exception(tmp_path):
    with pytest.raises(formica.ScenarioError) as e:
        formica.Simulation("worlds/none.toml")
    assert "none.toml" in e.value.file
    bad = 'world = "u-trap.png"\n[potential]\nkind = "spring"\nlol = 3\n'
    with pytest.raises(formica.ScenarioError) as e:
        formica.Simulation(bad, base="worlds")
    assert e.value.line == 4 and "lol" in str(e.value)
    with pytest.raises(formica.ScenarioError):
        formica.Simulation(b"not a picture")
    with pytest.raises(formica.ScenarioError):
        formica.Simulation(np.zeros((4, 4), dtype=np.uint8))
    with pytest.raises(formica.ScenarioError):
        formica.Simulation(np.zeros((8, 8, 3), dtype=np.uint8))  # no leader
    with pytest.raises(formica.LinkError):
        formica.Simulation("https://example.invalid/#s=AAAAnotalink")
    link = formica.Simulation("worlds/test8.toml").save_link()
    with pytest.raises(formica.SettingError):
        formica.Simulation(link, seed=3)  # a link replays its own parameters
    with pytest.raises(TypeError):
        formica.Simulation(3.5)
    with pytest.raises(formica.LimitError):
        formica.Simulation("worlds/test8.toml").step(formica.MAX_STEPS + 1)
    law = tmp_path / "broken.rhai"
    law.write_text("fn control(me, neighbours, leader) {\n    let x = [];\n    x[5]\n}\n")
    s = formica.Simulation("worlds/test8.toml", controller__kind="script", controller__script=str(law))
    with pytest.raises(formica.LawError) as e:
        s.step(10)
    assert e.value.step == 1 and e.value.robot == 0 and "line 3" in str(e.value)
    assert s.halted is not None
    assert issubclass(formica.LawError, formica.FormicaError)


def test_pixels_bytes_and_toml_text_make_the_same_world():
    with open("worlds/free-4.png", "rb") as f:
        png = f.read()
    from_bytes = formica.Simulation(png)
    from_path = formica.Simulation("worlds/free-4.png")
    assert from_bytes.world_hash == from_path.world_hash
    from_bytes.step(200)
    from_path.step(200)
    assert from_bytes.trajectory_hash == from_path.trajectory_hash
    # The bitmap convention as an array: black walls, red leader, green robots.
    px = np.full((40, 60, 3), 255, dtype=np.uint8)
    px[0, :] = px[-1, :] = 0
    px[20, 10] = (255, 0, 0)
    px[20, 20] = px[25, 20] = (0, 255, 0)
    s = formica.Simulation(px)
    assert s.robots == 2
    with open("worlds/test8.toml") as f:
        text = f.read()
    a = formica.Simulation(text, base="worlds")
    b = formica.Simulation("worlds/test8.toml")
    a.step(100)
    b.step(100)
    assert a.trajectory_hash == b.trajectory_hash


def test_the_gil_is_released_while_it_steps():
    s = formica.Simulation("worlds/test11.toml", record=False)
    started = threading.Event()

    def work():
        started.set()
        s.step(30000)

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    seen_busy = False
    while t.is_alive():
        try:
            s.steps  # borrows the simulation the other thread is stepping
        except RuntimeError:
            seen_busy = True  # Python ran here while Rust stepped there
            break
    t.join()
    assert seen_busy, "the main thread never ran during the step"
    assert s.steps == 30000
