"""Optional numba: ``njit`` is ``numba.njit`` when numba is installed and ``RACELAB_NUMBA != "0"``,
and the identity decorator otherwise (pattern of pvlib ``spa.py``). The NumPy path is the reference.

Cache freshness across modules
------------------------------
numba's on-disk cache (``cache=True``) keys a compiled function on the source of *its own file*
only. A kernel that calls kernels of other files -- the compiled race loop
(:mod:`racelab.sim.fleet_loop`) calls the physics, crew, interaction, shadow and wind kernels --
embeds their machine code, so after an edit of ``sim/interact.py`` alone numba would load the race
loop with the *old* interaction code (found in session 3: the compiled loop and the per-step loop
then sail different races). Here every racelab kernel's cache stamp is its file's stamp *plus* a
SHA-256 of every racelab module that defines kernels (:data:`KERNEL_MODULES`): a change in any of
them recompiles every kernel once. Installed through numba's cache-locator list (numba 0.68's
``CacheImpl._locator_classes``); if a future numba moves it, :data:`CACHE_GUARD` is False and
cross-module kernels are compiled without the disk cache instead (slower start, never stale).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

try:  # pragma: no cover - depends on the environment
    if os.environ.get("RACELAB_NUMBA", "1") == "0":
        raise ImportError
    import numba as _numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    _numba = None
    HAVE_NUMBA = False

_ROOT = Path(__file__).resolve().parent
#: the modules whose kernels call each other; their sources together stamp every racelab kernel cache
KERNEL_MODULES = ("_jit.py", "physics/fast.py", "crew/fleet_kernels.py", "sim/interact.py", "sim/fleet_loop.py",
                  "wind/shadow.py", "wind/compiled.py")


def kernel_sources_hash() -> str:
    """SHA-256 of the sources of :data:`KERNEL_MODULES` (missing files count as empty)."""
    h = hashlib.sha256()
    for rel in KERNEL_MODULES:
        p = _ROOT / rel
        h.update(rel.encode())
        h.update(p.read_bytes() if p.exists() else b"")
    return h.hexdigest()


def _install_cache_guard() -> bool:
    """Prepend racelab's locators (own-file stamp + :func:`kernel_sources_hash`) to numba's list."""
    try:
        from numba.core import caching as C

        base = [c for c in (getattr(C, "UserProvidedCacheLocator", None), getattr(C, "InTreeCacheLocator", None),
                            getattr(C, "UserWideCacheLocator", None)) if c is not None]
        impl = getattr(C, "CacheImpl", None) or getattr(C, "_CacheImpl", None)
        if not base or impl is None or not hasattr(impl, "_locator_classes"):
            return False
        stamp = kernel_sources_hash()
        root = str(_ROOT)

        def guarded(cls):
            class Guarded(cls):
                def get_source_stamp(self):
                    return (super().get_source_stamp(), stamp)

                @classmethod
                def from_function(klass, py_func, py_file):
                    if not os.path.abspath(py_file).startswith(root):
                        return None
                    return super().from_function(py_func, py_file)

            Guarded.__name__ = Guarded.__qualname__ = f"Racelab{cls.__name__}"
            return Guarded

        mine = [guarded(c) for c in base]
        have = {k.__name__ for k in impl._locator_classes}
        impl._locator_classes[:0] = [c for c in mine if c.__name__ not in have]
        return True
    except Exception:  # pragma: no cover - a numba without the locator list
        return False


#: True when racelab's kernel caches are stamped with :func:`kernel_sources_hash`
CACHE_GUARD = _install_cache_guard() if HAVE_NUMBA else False


def njit(*args, **kwargs):
    """``numba.njit(cache=True, ...)`` if available, else a no-op decorator. Without
    :data:`CACHE_GUARD` a kernel asking for ``cross_module=True`` is not cached (see the module docstring)."""
    cross = kwargs.pop("cross_module", False)
    if HAVE_NUMBA:
        kwargs.setdefault("cache", CACHE_GUARD or not cross)
        return _numba.njit(*args, **kwargs)
    if len(args) == 1 and callable(args[0]) and not kwargs:
        return args[0]
    return lambda f: f
