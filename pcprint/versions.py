"""The versions pcprint runs with: ``pcprint --version``, the report's ``tool`` block and
the internal-error line. Read from installed package metadata, so nothing is imported."""

from __future__ import annotations

import platform
from importlib import metadata

from pcprint import __version__

#: the direct runtime dependencies, in the order ``--version`` prints them
PACKAGES = ("manifold3d", "trimesh", "numpy", "scipy", "click", "ruamel.yaml", "matplotlib")


def package_version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def versions() -> dict[str, str]:
    """{"pcprint": ..., each of PACKAGES: ..., "python": ...}."""
    out = {"pcprint": __version__}
    out.update({name: package_version(name) for name in PACKAGES})
    out["python"] = f"{platform.python_version()} ({platform.python_implementation()}, {platform.system().lower()})"
    return out


def version_text() -> str:
    """What ``pcprint --version`` prints: one ``name version`` per line."""
    return "\n".join(f"{name} {version}" for name, version in versions().items())
