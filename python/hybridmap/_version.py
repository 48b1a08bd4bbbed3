"""The package version, written once: ``project(hybridmap VERSION ...)`` in CMakeLists.txt.

scikit-build-core reads it from there into the wheel's metadata (pyproject.toml's dynamic
version), and CMake compiles it into ``_core.__version__``: an installed package reports its
metadata, a build tree without metadata (a CMake build on ``PYTHONPATH``) its compiled module.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version


def package_version() -> str:
    """The version of hybridmap as installed (e.g. '0.1.0')."""
    try:
        return version("hybridmap")
    except PackageNotFoundError:
        from . import _core

        return str(_core.__version__)


__version__ = package_version()
