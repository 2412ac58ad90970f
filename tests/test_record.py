"""Tests for mjsmc.record: the headless Rerun recorder and its read-back."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import warnings
from collections import Counter
from pathlib import Path

import mujoco
import numpy as np
import pytest
import rerun as rr
from rerun.chunk import RrdReader

from mjsmc.record import Recorder, read_series

XML = """
<mujoco model="tiny">
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1" rgba="0.8 0.8 0.8 1"/>
    <body name="link" pos="0 0 1">
      <joint name="hinge" type="hinge" axis="0 1 0"/>
      <geom name="cap" type="capsule" fromto="0 0 0 0.5 0 0" size="0.05" rgba="1 0 0 1"/>
      <geom name="blk" type="box" pos="0.5 0 0" size="0.1 0.05 0.02" rgba="0 1 0 1"/>
      <geom type="sphere" pos="0.6 0 0" size="0.04" rgba="0 0 1 1"/>
      <geom name="cyl" type="cylinder" pos="0 0 -0.1" size="0.03 0.05" euler="90 0 0"/>
    </body>
  </worldbody>
</mujoco>
"""

# A second model for the remaining geom kinds (mesh, ellipsoid) and a name clash.
XML_MORE = """
<mujoco model="more">
  <asset>
    <mesh name="tet" vertex="0 0 0  1 0 0  0 1 0  0 0 1" scale="0.2 0.2 0.2"/>
  </asset>
  <worldbody>
    <geom name="a" type="sphere" size="0.1"/>
    <body name="a" pos="0 0 1">
      <freejoint/>
      <geom name="tetra" type="mesh" mesh="tet" rgba="1 1 0 1"/>
      <geom name="ell" type="ellipsoid" size="0.1 0.2 0.3"/>
    </body>
    <body pos="1 0 0">
      <joint type="hinge"/>
      <geom type="box" size="0.1 0.1 0.1"/>
    </body>
  </worldbody>
</mujoco>
"""

VIEWS = {"q vs q_d": ["q", "q_d"], "sigma": ["ctrl/sigma"]}
BLOCK = 50
NBLOCKS = 3


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(XML)


def _block(rng: np.random.Generator, m: mujoco.MjModel, i: int):
    ticks = (np.arange(i * BLOCK, (i + 1) * BLOCK, dtype=np.int64) * 1_000_000) + 7  # 1 kHz, odd ns offset
    signals = {"q": rng.standard_normal((BLOCK, 2)), "q_d": rng.standard_normal((BLOCK, 2)),
               "ctrl/sigma": rng.standard_normal((BLOCK, 3))}
    xpos = rng.standard_normal((BLOCK, m.nbody, 3))
    xquat = rng.standard_normal((BLOCK, m.nbody, 4))
    xquat /= np.linalg.norm(xquat, axis=-1, keepdims=True)
    return ticks, signals, xpos, xquat


def _record(path: Path, m: mujoco.MjModel, nblocks: int = NBLOCKS, seed: int = 0):
    rng = np.random.default_rng(seed)
    blocks = [_block(rng, m, i) for i in range(nblocks)]
    with Recorder(path, m, views=VIEWS, recording_id="test-run",
                  channel_names={"q": ["shoulder", "elbow"]}) as rec:
        for b in blocks:
            rec.log_block(*b)
    return blocks


def _chunks(path: Path):
    return RrdReader(path).stream().to_chunks()


@pytest.fixture()
def recorded(tmp_path, model):
    path = tmp_path / "run.rrd"
    blocks = _record(path, model)
    return path, blocks


def _expected(blocks, name):
    t = np.concatenate([b[0] for b in blocks])
    v = np.concatenate([b[1][name] for b in blocks])
    return t, v


# (a) exact round trip of values and times
def test_read_series_round_trips_exactly(recorded):
    path, blocks = recorded
    series = read_series(path)
    assert set(series) == {"q", "q_d", "ctrl/sigma"}
    for name in series:
        t, v = series[name]
        te, ve = _expected(blocks, name)
        assert t.dtype == np.int64 and v.dtype == np.float64
        assert v.shape == ve.shape
        np.testing.assert_array_equal(t, te)
        np.testing.assert_array_equal(v, ve)  # float64 round-trips bit-exactly


def test_read_series_sorts_by_time(tmp_path, model):
    path = tmp_path / "unsorted.rrd"
    rng = np.random.default_rng(1)
    b0, b1 = _block(rng, model, 0), _block(rng, model, 1)
    with Recorder(path, model, views={}) as rec:
        rec.log_block(b1[0], {"q": b1[1]["q"]})  # later block first
        rec.log_block(b0[0], {"q": b0[1]["q"]})
    t, v = read_series(path)["q"]
    assert np.all(np.diff(t) > 0)
    np.testing.assert_array_equal(v, np.concatenate([b0[1]["q"], b1[1]["q"]]))


# (b) scene meshes and body transforms
def test_file_holds_meshes_and_transforms(recorded, model):
    path, blocks = recorded
    chunks = _chunks(path)
    meshes = {}
    transforms = []
    for c in chunks:
        rb = c.to_record_batch()
        if "Mesh3D:vertex_positions" in rb.schema.names:
            assert c.is_static
            meshes[c.entity_path] = rb
        if "Transform3D:translation" in rb.schema.names and not c.is_static:
            transforms.append((c.entity_path, rb))

    expected_paths = {"/world/floor", "/world/link/cap", "/world/link/blk", "/world/link/geom3", "/world/link/cyl"}
    assert set(meshes) == expected_paths
    assert model.ngeom == len(expected_paths)
    for ep, rb in meshes.items():
        names = rb.schema.names
        assert "Mesh3D:triangle_indices" in names
        assert "Mesh3D:vertex_normals" in names
        assert "Mesh3D:albedo_factor" in names
        n_v = len(rb.column("Mesh3D:vertex_positions").flatten())
        n_n = len(rb.column("Mesh3D:vertex_normals").flatten())
        assert n_v == n_n > 0
        # each geom carries its local pose as a static transform
        assert "Transform3D:translation" in names and "Transform3D:quaternion" in names

    # box extents equal 2*size in the geom frame
    verts = np.array(meshes["/world/link/blk"].column("Mesh3D:vertex_positions").flatten().to_pylist())
    np.testing.assert_allclose(verts.max(0) - verts.min(0), 2 * model.geom_size[model.geom("blk").id], rtol=1e-6)
    # colour from geom_rgba, packed as RGBA u32
    red = meshes["/world/link/cap"].column("Mesh3D:albedo_factor").flatten().to_pylist()
    assert red == [0xFF0000FF]

    # capsule local pose from the compiled fromto
    cap = meshes["/world/link/cap"]
    np.testing.assert_allclose(np.array(cap.column("Transform3D:translation").flatten().to_pylist())[0],
                               model.geom_pos[model.geom("cap").id], atol=1e-6)

    # body transform: one chunk per block, values = MuJoCo pose (float32, quaternion reordered to xyzw)
    assert [ep for ep, _ in transforms] == ["/world/link"] * NBLOCKS
    got_t = np.concatenate([np.array(rb.column("Transform3D:translation").flatten().to_pylist()) for _, rb in transforms])
    got_q = np.concatenate([np.array(rb.column("Transform3D:quaternion").flatten().to_pylist()) for _, rb in transforms])
    xpos = np.concatenate([b[2][:, 1] for b in blocks])
    xquat = np.concatenate([b[3][:, 1] for b in blocks])
    np.testing.assert_allclose(got_t, xpos, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(got_q, xquat[:, [1, 2, 3, 0]], rtol=1e-6, atol=1e-6)


def test_series_styling_and_blueprint(recorded):
    path, _ = recorded
    names = {}
    for c in _chunks(path):
        rb = c.to_record_batch()
        if c.is_static and "SeriesLines:names" in rb.schema.names:
            names[c.entity_path] = rb.column("SeriesLines:names").flatten().to_pylist()
    assert names == {"/series/q": ["shoulder", "elbow"], "/series/q_d": ["q_d[0]", "q_d[1]"],
                     "/series/ctrl/sigma": ["ctrl/sigma[0]", "ctrl/sigma[1]", "ctrl/sigma[2]"]}

    reader = RrdReader(path)
    rec_store, = reader.recordings()
    assert (rec_store.application_id, rec_store.recording_id) == ("mjsmc", "test-run")
    bp, = reader.blueprints()
    cols: dict[str, dict[str, list]] = {}
    for c in reader.stream(store=bp).to_chunks():
        rb = c.to_record_batch()
        entry = cols.setdefault(c.entity_path, {})
        for k in rb.schema.names:
            if ":" in k:  # component columns only (skip row ids and the log_time index)
                entry[k] = rb.column(k).to_pylist()[-1]
    views = {}  # title -> (class, origin, query)
    for ep, entry in cols.items():
        if "ViewBlueprint:class_identifier" in entry:
            views[entry["ViewBlueprint:display_name"][0]] = (
                entry["ViewBlueprint:class_identifier"][0], entry["ViewBlueprint:space_origin"][0],
                cols[ep + "/ViewContents"]["ViewContents:query"])
    assert views == {
        "scene": ("3D", "/world", ["$origin/**"]),
        "q vs q_d": ("TimeSeries", "/", ["/series/q", "/series/q_d"]),
        "sigma": ("TimeSeries", "/", ["/series/ctrl/sigma"]),
    }
    # Horizontal(3D view, Vertical(time series...))
    kinds = {ep: e["ContainerBlueprint:container_kind"][0] for ep, e in cols.items()
             if "ContainerBlueprint:container_kind" in e}
    assert sorted(kinds.values()) == [2, 3]  # 2 = horizontal, 3 = vertical


def test_more_geom_kinds_and_name_clash(tmp_path):
    m = mujoco.MjModel.from_xml_string(XML_MORE)
    path = tmp_path / "more.rrd"
    with Recorder(path, m, views={}) as rec:
        # world geom "a" and body "a" must not share an entity
        assert rec.body_paths == ["world", "world/a", "world/body2"]
        assert rec.geom_paths == ["world/a_1", "world/a/tetra", "world/a/ell", "world/body2/geom3"]
    meshes = {c.entity_path: c.to_record_batch() for c in _chunks(path)
              if "Mesh3D:vertex_positions" in c.to_record_batch().schema.names}
    assert set(meshes) == {"/world/a_1", "/world/a/tetra", "/world/a/ell", "/world/body2/geom3"}
    tet = np.array(meshes["/world/a/tetra"].column("Mesh3D:vertex_positions").flatten().to_pylist())
    mid = m.geom("tetra").dataid[0]
    ref = m.mesh_vert[m.mesh_vertadr[mid]: m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
    # same point set (vertices are split for flat shading: 4 faces x 3 corners)
    assert len(tet) == 12
    uniq = np.unique(tet, axis=0)
    np.testing.assert_allclose(uniq, np.unique(np.asarray(ref, dtype=np.float64), axis=0), atol=1e-7)
    normals = np.array(meshes["/world/a/tetra"].column("Mesh3D:vertex_normals").flatten().to_pylist())
    centroid_dir = tet - tet.mean(0)
    assert np.all(np.einsum("ij,ij->i", normals, centroid_dir) > 0)  # outward, flat per face
    ell = np.array(meshes["/world/a/ell"].column("Mesh3D:vertex_positions").flatten().to_pylist())
    np.testing.assert_allclose(ell.max(0), [0.1, 0.2, 0.3], rtol=1e-5)


# (c) the bundled CLI verifies the file
@pytest.mark.slow
@pytest.mark.subprocess
def test_rrd_verify(recorded):
    path, _ = recorded
    res = subprocess.run([sys.executable, "-m", "rerun", "rrd", "verify", str(path)],
                         capture_output=True, text=True, timeout=120)
    out = res.stdout + res.stderr  # the message goes to stderr
    assert res.returncode == 0, out
    assert "1 file verified" in out, out
    # finished with a footer: store() needs the manifest and warns about "legacy" files without one
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        RrdReader(path).store()


# (d) exception inside `with` still yields a readable, finished file
def test_exception_inside_with_closes_file(tmp_path, model):
    path = tmp_path / "boom.rrd"
    rng = np.random.default_rng(2)
    blocks = [_block(rng, model, i) for i in range(2)]
    with pytest.raises(RuntimeError, match="boom"):
        with Recorder(path, model, views=VIEWS) as rec:
            for b in blocks:
                rec.log_block(*b)
            raise RuntimeError("boom")
    assert rec.closed
    rec.close()  # idempotent
    with pytest.raises(RuntimeError, match="closed"):
        rec.log_block(*blocks[0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        RrdReader(path).store()  # footer present
    series = read_series(path)
    for name in ("q", "q_d", "ctrl/sigma"):
        te, ve = _expected(blocks, name)
        np.testing.assert_array_equal(series[name][0], te)
        np.testing.assert_array_equal(series[name][1], ve)


@pytest.mark.slow
@pytest.mark.subprocess
def test_hard_crash_loses_at_most_the_current_block(tmp_path):
    """A process killed mid-run (no close, no footer) keeps every flushed block."""
    path = tmp_path / "crash.rrd"
    script = textwrap.dedent(f"""
        import os, numpy as np, mujoco
        from mjsmc.record import Recorder
        m = mujoco.MjModel.from_xml_string({XML!r})
        rec = Recorder({str(path)!r}, m, views={{}})
        for i in range(2):
            t = np.arange(i * 10, i * 10 + 10, dtype=np.int64) * 1000
            rec.log_block(t, {{"q": np.full((10, 2), float(i))}})
        os._exit(1)
    """)
    root = Path(__file__).resolve().parents[1]
    res = subprocess.run([sys.executable, "-c", script], cwd=root, capture_output=True, text=True, timeout=120,
                         env={**__import__("os").environ, "PYTHONPATH": str(root)})
    assert res.returncode == 1, res.stderr
    t, v = read_series(path)["q"]
    assert t.tolist() == list(range(0, 20_000, 1000))
    np.testing.assert_array_equal(v[:, 0], np.repeat([0.0, 1.0], 10))


# (e) one send per signal/body per block, not per row
def test_sends_are_per_block(tmp_path, model, monkeypatch):
    calls: Counter[str] = Counter()
    logs: Counter[str] = Counter()
    orig_send, orig_log = rr.RecordingStream.send_columns, rr.RecordingStream.log

    def send(self, entity_path, *a, **kw):
        calls[entity_path] += 1
        return orig_send(self, entity_path, *a, **kw)

    def log(self, entity_path, *a, **kw):
        logs[entity_path] += 1
        return orig_log(self, entity_path, *a, **kw)

    monkeypatch.setattr(rr.RecordingStream, "send_columns", send)
    monkeypatch.setattr(rr.RecordingStream, "log", log)
    path = tmp_path / "count.rrd"
    _record(path, model)
    assert calls == {"series/q": NBLOCKS, "series/q_d": NBLOCKS, "series/ctrl/sigma": NBLOCKS, "world/link": NBLOCKS}
    # log() on the recording is only used for static things: view coordinates, 5 geoms, 3 series styles
    # (the blueprint's own entities, view/..., container/..., viewport, are logged by rerun itself)
    scene_logs = {ep: n for ep, n in logs.items() if ep.split("/")[0] in ("world", "series")}
    assert sum(scene_logs.values()) == 1 + model.ngeom + 3
    assert set(scene_logs.values()) == {1}

    per_entity = Counter(c.entity_path for c in _chunks(path) if not c.is_static)
    for ep in ("/series/q", "/series/q_d", "/series/ctrl/sigma", "/world/link"):
        assert per_entity[ep] <= NBLOCKS
    rows = Counter()
    for c in _chunks(path):
        if not c.is_static:
            rows[c.entity_path] += c.num_rows
    assert rows["/series/q"] == NBLOCKS * BLOCK


def test_input_validation(tmp_path, model):
    with pytest.raises(ValueError, match="bad signal name"):
        Recorder(tmp_path / "x.rrd", model, views={"v": ["a b"]})
    assert not (tmp_path / "x.rrd").exists()  # validated before the file is created
    with Recorder(tmp_path / "y.rrd", model, views={}, channel_names={"q": ["a"]}) as rec:
        t = np.arange(3, dtype=np.int64)
        with pytest.raises(TypeError, match="integer"):
            rec.log_block(t * 1e-3, {"u": np.zeros((3, 1))})  # float seconds: refused
        with pytest.raises(ValueError, match="channel_names"):
            rec.log_block(t, {"q": np.zeros((3, 2))})
        with pytest.raises(ValueError, match="shape"):
            rec.log_block(t, {"u": np.zeros((4, 1))})
        with pytest.raises(ValueError, match="xpos"):
            rec.log_block(t, {"u": np.zeros((3, 1))}, xpos=np.zeros((3, 1, 3)))
        rec.log_block(t, {"u": np.zeros(3)})  # 1-D is one channel
        with pytest.raises(ValueError, match="channels"):
            rec.log_block(t, {"u": np.zeros((3, 2))})
    assert read_series(tmp_path / "y.rrd")["u"][1].shape == (3, 1)
