"""The simulator's cached truth terrain is keyed by what it was made from: editing the site
file, or a mesh file it references, gives a new truth; a corrupt entry is rebuilt (issue 11)."""

from __future__ import annotations

import shutil
from dataclasses import replace
from pathlib import Path

import pytest
from pvt_rover_sim.truth import TruthSpec, cache_dir, truth_terrain

from pvt_app.files.cache import referenced_files, site_fingerprint
from pvt_app.world import open_world

SITES = Path(__file__).resolve().parents[2] / "sites"


@pytest.fixture
def rock(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of the mesh-rock site and its mesh, and an empty cache."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    for name in ("mesh-rock.yaml", "mesh-rock.ply"):
        shutil.copy(SITES / name, tmp_path / name)
    return tmp_path / "mesh-rock.yaml"


def truth_of(site: Path) -> str:
    """Where the site's truth came from: 'generated' or 'cache' (a coarse spec, for speed)."""
    world = open_world(site).world
    spec = TruthSpec.for_model(world.model, world.positions)
    spec = replace(spec, edge_m=spec.edge_m * 4)
    return truth_terrain(world.model, spec, seed=0, site=world.loaded).source


def add_ply_comment(path: Path) -> None:
    """Change the file's bytes, not its geometry: one more header comment."""
    data = path.read_bytes()
    path.write_bytes(data.replace(b"end_header\n", b"comment edited\nend_header\n", 1))


def test_the_site_fingerprint_covers_the_referenced_mesh(rock: Path) -> None:
    loaded = open_world(rock).loaded
    assert referenced_files(loaded) == [(rock.parent / "mesh-rock.ply").resolve()]
    before = site_fingerprint(loaded)
    add_ply_comment(rock.parent / "mesh-rock.ply")
    assert site_fingerprint(loaded) != before


def test_editing_the_site_or_its_mesh_invalidates_the_cached_truth(rock: Path) -> None:
    assert truth_of(rock) == "generated"
    assert truth_of(rock) == "cache"
    rock.write_text(rock.read_text() + "\n# an edit that changes no geometry\n")
    assert truth_of(rock) == "generated"
    assert truth_of(rock) == "cache"
    add_ply_comment(rock.parent / "mesh-rock.ply")  # same geometry, other bytes
    assert truth_of(rock) == "generated"
    assert truth_of(rock) == "cache"


def test_a_corrupt_cache_entry_is_rebuilt_not_trusted(rock: Path) -> None:
    assert truth_of(rock) == "generated"
    [entry] = cache_dir().glob("*.ply")
    entry.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 9")  # cut short
    assert truth_of(rock) == "generated"
    assert truth_of(rock) == "cache"
