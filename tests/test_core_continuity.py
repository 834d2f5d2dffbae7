"""Density is continuous where the repetition could cut it: sector planes, the atan branch
cut, petal sector lines, and the head bound. Each check is also run on the failure variant
the article met (a define that brings it back), to show the check would catch it."""

import numpy as np
import pytest

from bloom_passage.probe import Probe

COMPONENTS = ("petal", "stem", "core", "calyx", "wall")
EPS = 2e-5  # half the gap between the two sides of a cut, m
# Largest side-to-side difference of a continuous density over 2*EPS: |grad rho| < ~1/tau
# ~ 110 /m, so ~0.005. Measured (python -m pytest tests/test_core_continuity.py, values
# printed by the helpers here): sector planes 0.0059, branch cut 0.0098, petal lines 0.017;
# the failure variants jump by 0.9994, 1.0 and 0.9999.
JUMP_TOLERANCE = 0.05


def _jumps(probe, side_a, side_b):
    a, b = probe.scene(side_a), probe.scene(side_b)
    worst, material = 0.0, 0
    for key in COMPONENTS:
        present = (a[key] > 0.05) | (b[key] > 0.05)
        if key != "wall":  # the wall crosses every plane; count flower material
            material += int(present.sum())
        if present.any():
            worst = max(worst, float(np.abs(a[key] - b[key])[present].max()))
    return worst, material, a, b


def _sector_plane_check(defines, sector_plane_points):
    worst, material = 0.0, 0
    for seed in (1, 2, 4, 9):
        probe = Probe(seed=seed, cam_z=0.0, defines=defines)
        jump, count, _, _ = _jumps(probe, *sector_plane_points(probe, list(range(0, 6)), EPS))
        worst, material = max(worst, jump), material + count
    return worst, material


def test_density_continuous_across_sector_planes(gl_context, sector_plane_points):
    worst, material = _sector_plane_check({}, sector_plane_points)
    assert material > 20, "the check must see flower material on the sector planes (measured 43)"
    assert worst < JUMP_TOLERANCE


@pytest.mark.slow  # 1.9 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_sector_plane_check_catches_clipped_corollas(gl_context, sector_plane_points):
    worst, _ = _sector_plane_check({"BP_NO_SECTOR_NEIGHBOUR": 1}, sector_plane_points)
    assert worst > 0.3


def _branch_cut_points(probe, rings):
    info = probe.rings(rings)
    radii, heights = np.meshgrid(np.linspace(0.2, 2.4, 160), np.linspace(-1.3, 1.3, 90))
    side_a, side_b = [], []
    for index in range(len(rings)):
        centre, ring_z = info["center"][index], info["z"][index]
        base = np.stack([centre[0] - radii, np.full_like(radii, centre[1]), ring_z + heights], axis=-1).reshape(-1, 3)
        side_a.append(base + [0.0, EPS, 0.0])  # theta just below +pi
        side_b.append(base - [0.0, EPS, 0.0])  # theta just above -pi
    return np.concatenate(side_a), np.concatenate(side_b)


@pytest.mark.parametrize("raw_ids", [False, True], ids=["canonical", "raw-ids-variant"])
def test_flowers_are_whole_across_the_atan_branch_cut(gl_context, raw_ids):
    defines = {"BP_RAW_CELL_IDS": 1} if raw_ids else {}
    worst, material, same_flower = 0.0, 0, True
    for seed in (1, 2, 3, 5, 8, 13):
        probe = Probe(seed=seed, cam_z=0.0, defines=defines)
        jump, count, a, b = _jumps(probe, *_branch_cut_points(probe, list(range(0, 5))))
        worst, material = max(worst, jump), material + count
        flower = (a["petal"] + a["core"] + a["calyx"] > 0.05) & (b["petal"] + b["core"] + b["calyx"] > 0.05)
        same_flower &= bool(np.all(a["flower_id"][flower] == b["flower_id"][flower]))
    assert material > 100
    if raw_ids:
        assert worst > 0.3 or not same_flower  # the split the article saw
    else:
        assert worst < JUMP_TOLERANCE
        assert same_flower


def _open_heads(probe, rings=range(0, 3), parity=None):
    """Open heads (per-petal variation is zero in bud) of these rings; parity 1: odd petal
    counts only, 0: even only."""
    rings = np.repeat(np.asarray(list(rings)), 6)
    cells = probe.cells(rings, np.tile(np.arange(6), len(rings) // 6))
    keep = cells["open"] > 0.5
    if parity is not None:
        keep &= cells["petal_count"] % 2 == parity
    return {k: v[keep] for k, v in cells.items()}


def _head_points(cells, index, psi, radial, height):
    x_axis = np.cross(cells["head_y"][index], cells["head_z"][index])
    return (
        cells["center"][index]
        + np.multiply.outer(radial * np.cos(psi), x_axis)
        + np.multiply.outer(height, cells["head_y"][index])
        + np.multiply.outer(radial * np.sin(psi), cells["head_z"][index])
    ).reshape(-1, 3)


def _petal_line_check(defines, parity):
    probe = Probe(seed=2, cam_z=0.0, defines=defines)
    cells = _open_heads(probe, range(-1, 3), parity)
    assert len(cells["center"]) >= 3
    side_a, side_b = [], []
    radial, height = np.meshgrid(np.linspace(0.12, 0.48, 60), np.linspace(-0.10, 0.08, 50))
    for index in range(len(cells["center"])):
        step = 2 * np.pi / cells["petal_count"][index]
        for line in range(cells["petal_count"][index]):
            psi = cells["petal_rotation"][index] + (line + 0.5) * step
            psi = (psi + np.pi) % (2 * np.pi) - np.pi
            delta = EPS / radial
            side_a.append(_head_points(cells, index, psi + delta, radial, height))
            side_b.append(_head_points(cells, index, psi - delta, radial, height))
    return _jumps(probe, np.concatenate(side_a), np.concatenate(side_b))[:2]


# Flowers with odd and with even petal counts, apart. Measured (odd / even): the largest jump
# 0.0097 / 0.0097 over 50465 / 64622 material points; clipped petals jump by 0.998 / 0.9998.
PARITIES = pytest.mark.parametrize("parity", [1, 0], ids=["odd-count", "even-count"])


@PARITIES
@pytest.mark.slow  # 4.9 s for 2 cases (--durations, 2 cores, load 2-5; docs/testing.md)
def test_density_continuous_across_petal_sector_lines(gl_context, parity):
    worst, material = _petal_line_check({}, parity)
    assert material > 1000
    assert worst < JUMP_TOLERANCE


@PARITIES
@pytest.mark.slow  # 5.1 s for 2 cases (--durations, 2 cores, load 2-5; docs/testing.md)
def test_petal_line_check_catches_clipped_petals(gl_context, parity):
    worst, _ = _petal_line_check({"BP_NO_PETAL_NEIGHBOUR": 1}, parity)
    assert worst > 0.3


def _head_branch_cut_check(defines, parity):
    """Both sides of each open head's own atan branch cut (psi = +-pi in the head frame),
    where petal slots wrap from N - 1 to 0: the petal there must be one petal. Petal ids are
    compared on heads whose cut passes within a quarter petal angle of a petal's centre line
    (elsewhere own and neighbour may swap across it, as at any petal line)."""
    worst, material, same_petal = 0.0, 0, True
    radial, height = np.meshgrid(np.linspace(0.12, 0.48, 60), np.linspace(-0.10, 0.08, 50))
    for seed in (2, 5):
        probe = Probe(seed=seed, cam_z=0.0, defines=defines)
        cells = _open_heads(probe, range(-1, 3), parity)
        side_a, side_b, central = [], [], []
        for index in range(len(cells["center"])):
            delta = EPS / radial
            side_a.append(_head_points(cells, index, np.pi - delta, radial, height))
            side_b.append(_head_points(cells, index, -np.pi + delta, radial, height))
            angle = 2 * np.pi / cells["petal_count"][index]
            offset = np.pi - cells["petal_rotation"][index]
            off_centre = abs(offset - np.round(offset / angle) * angle)
            central.append(np.full(radial.size, off_centre < 0.25 * angle))
        jump, count, a, b = _jumps(probe, np.concatenate(side_a), np.concatenate(side_b))
        worst, material = max(worst, jump), material + count
        petal = (a["petal"] > 0.05) & (b["petal"] > 0.05) & np.concatenate(central)
        same_petal &= bool(np.all(a["petal_id"][petal] == b["petal_id"][petal]))
    return worst, material, same_petal


@PARITIES
@pytest.mark.parametrize("raw_ids", [False, True], ids=["canonical", "raw-ids-variant"])
def test_petals_are_whole_across_the_heads_branch_cut(gl_context, parity, raw_ids):
    """Measured (odd / even counts): canonical ids jump by at most 0.011 / 0.016 over 6025 /
    6973 flower material points, one petal id on both sides; raw ids split the petal there
    (ids differ, jumps of 0.9986 / 0.99999)."""
    worst, material, same_petal = _head_branch_cut_check({"BP_RAW_CELL_IDS": 1} if raw_ids else {}, parity)
    assert material > 100
    if raw_ids:
        assert worst > 0.3 or not same_petal
    else:
        assert worst < JUMP_TOLERANCE and same_petal


@pytest.mark.parametrize("cam_z", [0.0, -12.0], ids=["open", "bud"])
def test_flower_density_fades_before_the_head_bound(gl_context, cam_z):
    """Nothing of the head is cut by its bound: the last 3 cm inside it are empty."""
    probe = Probe(seed=6, cam_z=cam_z)
    rings = np.repeat(np.arange(0, 3), 6)
    cells = probe.cells(rings, np.tile(np.arange(6), 3))
    head_radius = probe.constants()["head_radius"]
    rng = np.random.default_rng(3)
    direction = rng.normal(size=(len(rings), 3000, 3))
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    shell = head_radius - rng.uniform(0.0, 0.03, size=(len(rings), 3000, 1))
    points = (cells["center"][:, None, :] + direction * shell).reshape(-1, 3)
    fields = probe.scene(points)
    assert fields["petal"].max() < 1e-3
    assert fields["core"].max() < 1e-3 and fields["calyx"].max() < 1e-3


CAMERA_ZS = tuple(np.linspace(-4.0, 30.0, 9))


def _density_just_outside_head_bounds(seeds=(1, 4, 9), cam_zs=CAMERA_ZS):
    """Largest petal, core or calyx density within 2 cm outside each head's bound (the one
    the march uses at the head's bloom), with the detailed model evaluated there too, over
    bloom states from bud to open; points inside another head's bound are left out."""
    rng = np.random.default_rng(2)
    worst, points = 0.0, 0
    for seed in seeds:
        for cam_z in cam_zs:
            probe = Probe(seed=seed, cam_z=float(cam_z), detail_shell=0.2)
            first = int(np.floor(cam_z / probe.constants()["cell_lz"]))
            rings = np.repeat(np.arange(first - 1, first + 6), 6)
            cells = probe.cells(rings, np.tile(np.arange(6), len(rings) // 6))
            direction = rng.normal(size=(len(rings), 600, 3))
            direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
            radius = cells["extent"][:, None, None] + rng.uniform(0.0, 0.02, size=(len(rings), 600, 1))
            pts = (cells["center"][:, None, :] + direction * radius).reshape(-1, 3)
            own = np.repeat(np.arange(len(rings)), 600)
            apart = np.linalg.norm(pts[:, None, :] - cells["center"][None], axis=-1)
            apart[np.arange(len(pts)), own] = np.inf
            pts = pts[np.all(apart > cells["extent"][None] + 0.05, axis=1)]
            fields = probe.scene(pts)
            worst = max(worst, float(np.max([fields["petal"], fields["core"], fields["calyx"]])))
            points += len(pts)
    return worst, points


# Measured (python -m pytest tests/test_core_continuity.py -k bound): at most 8e-34 over
# 677000 points (3 seeds x 9 camera positions, bloom 0..1); with the per-petal length,
# width and droop spreads tripled in the sheet but not in the bound (the copy that went
# unchecked before petalVariation), 0.983.
OUTSIDE_BOUND_DENSITY = 1e-3


@pytest.mark.slow  # 2.5 s (--durations, 2 cores, load 2-5; docs/testing.md)
def test_head_bound_holds_the_whole_head_at_every_bloom(gl_context):
    worst, points = _density_just_outside_head_bounds()
    assert points > 300_000
    assert worst < OUTSIDE_BOUND_DENSITY


def test_bound_check_catches_a_sheet_that_outgrows_its_bound(gl_context, tmp_path, monkeypatch):
    import shutil

    from bloom_passage.resources import shader_dir

    mutated = tmp_path / "shaders"
    shutil.copytree(shader_dir(), mutated)
    source = (mutated / "petal_shape.glsl").read_text()
    needle = "PetalShape shape = petalVariation(fl, 2.0 * vec3(hl, hw, hd) - 1.0);"
    assert needle in source
    (mutated / "petal_shape.glsl").write_text(
        source.replace(needle, "PetalShape shape = petalVariation(fl, 3.0 * (2.0 * vec3(hl, hw, hd) - 1.0));")
    )
    monkeypatch.setenv("BLOOM_PASSAGE_SHADER_DIR", str(mutated))
    worst, _ = _density_just_outside_head_bounds(seeds=(1,), cam_zs=np.linspace(-4.0, 30.0, 5))
    assert worst > 0.3
