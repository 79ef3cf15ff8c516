"""numba's disk cache of racelab kernels is stamped with every kernel module's source (racelab._jit)."""

import pytest

from racelab import _jit

pytestmark = pytest.mark.skipif(not _jit.HAVE_NUMBA, reason="needs numba")


def test_cache_guard_is_installed_for_racelab_kernels():
    from racelab.sim import fleet_loop

    assert _jit.CACHE_GUARD
    impl = fleet_loop.run_segment._cache._impl
    loc = impl.locator
    assert type(loc).__name__.startswith("Racelab")
    own, deps = loc.get_source_stamp()
    assert deps == _jit.kernel_sources_hash()


def test_the_stamp_follows_every_kernel_module(tmp_path, monkeypatch):
    for rel in _jit.KERNEL_MODULES:
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(f"# {rel}\n")
    monkeypatch.setattr(_jit, "_ROOT", tmp_path)
    h0 = _jit.kernel_sources_hash()
    for rel in _jit.KERNEL_MODULES:
        p = tmp_path / rel
        old = p.read_text()
        p.write_text(old + "x = 1\n")
        assert _jit.kernel_sources_hash() != h0, rel
        p.write_text(old)
    assert _jit.kernel_sources_hash() == h0


def test_every_module_with_kernels_is_listed():
    from pathlib import Path

    root = Path(_jit.__file__).parent
    with_kernels = {str(p.relative_to(root)) for p in root.rglob("*.py") if "njit" in p.read_text()}
    assert with_kernels <= set(_jit.KERNEL_MODULES)
