"""The hash-locked install agrees with pyproject.toml and is what is installed."""

import re
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "requirements.lock"


def _locked() -> dict[str, tuple[str, str, list[str]]]:
    """Each locked package: (version, marker text, hashes), by canonical name."""
    entries: dict[str, tuple[str, str, list[str]]] = {}
    text = LOCK.read_text(encoding="utf-8")
    for block in re.split(r"\n(?=[a-z0-9])", text):
        head = block.split("\n", 1)[0]
        match = re.match(r"([A-Za-z0-9_.\-]+)==([^ ;\\]+)\s*(?:;\s*([^\\]+))?", head)
        if not match:
            continue
        name, version, marker = match.groups()
        hashes = re.findall(r"--hash=sha256:([0-9a-f]{64})", block)
        entries[canonicalize_name(name)] = (version, (marker or "").strip(), hashes)
    return entries


def _declared() -> list[Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    listed = project["dependencies"] + project["optional-dependencies"]["test"]
    return [Requirement(text) for text in listed]


def test_every_locked_package_is_pinned_with_hashes():
    locked = _locked()
    assert len(locked) > 20  # the parse found the file's packages, not nothing
    for name, (version, _, hashes) in locked.items():
        assert hashes, f"{name}=={version} has no hash in requirements.lock"


def test_the_lock_satisfies_every_declared_dependency():
    locked = _locked()
    for requirement in _declared():
        name = canonicalize_name(requirement.name)
        assert name in locked, f"{requirement} is in pyproject.toml but not in the lock"
        version = locked[name][0]
        assert requirement.specifier.contains(version, prereleases=True), (
            f"the lock pins {name}=={version}, which pyproject.toml's {requirement} refuses: "
            "run make lock"
        )
        for extra in requirement.extras:  # e.g. dask[distributed]: its extra's packages too
            for needed in metadata.requires(requirement.name) or []:
                wanted = Requirement(needed)
                if wanted.marker and wanted.marker.evaluate({"extra": extra}):
                    assert canonicalize_name(wanted.name) in locked, (
                        f"{requirement} needs {wanted.name}, which the lock lacks"
                    )


def test_what_is_installed_is_what_is_locked():
    """make installs from the lock: a package installed at another version means it did not."""
    environment = default_environment()
    for name, (version, marker, _) in _locked().items():
        if marker and not Requirement(f"{name}; {marker}").marker.evaluate(environment):
            continue
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            pytest.fail(f"{name}=={version} is locked but not installed: run make test")
        assert installed == version, f"{name} is {installed}, the lock says {version}"
