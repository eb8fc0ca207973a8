"""Destinations that fight back: a full disk, a read-only one, symbolic links, mount points.

Full and read-only disks are small tmpfs file systems mounted inside the sandbox (this needs
root or CAP_SYS_ADMIN; elsewhere those cases skip and say so). A mount point given as
``--out`` is where a rename from a staging folder beside it cannot work (another device).
"""

import json
import os
import shutil
import tempfile
from pathlib import Path

import pytest

from .support import RUN, assert_answered, assert_done, assert_refused

# --- A full disk ---------------------------------------------------------------------------


def full_disk(sandbox, mounts, size: str = "1m", free: int | None = None) -> Path:
    """A tmpfs of ``size`` holding a file of the user's; filled up to ``free`` bytes if given.

    1 MB holds no run's results (the figures alone are larger).
    """
    disk = mounts.tmpfs(sandbox.root / "disk", size)
    (disk / "mine.txt").write_text("the user's\n", encoding="utf-8")
    if free is not None:
        stat = os.statvfs(disk)
        room = stat.f_bavail * stat.f_frsize - free
        (disk / "filler").write_bytes(b"\0" * max(room, 0))
    return disk


def test_a_run_onto_a_full_disk_fails_and_leaves_the_disk_as_it_was(sandbox, mounts):
    disk = full_disk(sandbox, mounts)
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", disk / "res", "--no-replay", budget=RUN)
    assert_answered(outcome)
    assert outcome.code == 1, outcome.describe()  # a file that cannot be written
    sandbox.assert_untouched(before)


def test_a_run_onto_a_full_disk_says_so_in_one_line(sandbox, mounts):
    disk = full_disk(sandbox, mounts)
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", disk / "res", "--no-replay", budget=RUN)
    assert_refused(outcome, str(disk / "res"), "No space left", code=1)
    sandbox.assert_untouched(before)


def test_a_forced_run_onto_a_full_disk_keeps_the_previous_results(sandbox, mounts):
    disk = full_disk(sandbox, mounts, size="4m")
    shutil.copytree(sandbox.work / "prev", disk / "prev")
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "run", "base.yaml", "--out", disk / "prev", "--force", "--no-replay", budget=RUN
    )
    assert_answered(outcome)
    assert outcome.code == 1, outcome.describe()
    sandbox.assert_untouched(before)


@pytest.mark.parametrize("free", [0, 8192])
def test_a_diagram_onto_a_full_disk_says_so_and_leaves_nothing(sandbox, mounts, free):
    # With 8 KB free the .dot fits and the SVG beside it does not: that needs Graphviz.
    if free and shutil.which("dot") is None:
        pytest.skip(
            "the SVG is what overflows 8 KB: Graphviz's dot is not installed "
            "(Debian package graphviz)"
        )
    disk = full_disk(sandbox, mounts, free=free)
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagram", "base.yaml", "--out", disk / "graph.dot", budget=RUN)
    assert_refused(outcome, "No space left", code=1)
    sandbox.assert_untouched(before)


def test_a_sweep_onto_a_full_disk_says_so_and_leaves_nothing(sandbox, mounts):
    disk = full_disk(sandbox, mounts, free=0)
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "sweep", "sweep.yaml", "--out", disk / "s.csv", "--workers", "1", budget=RUN
    )
    assert_refused(outcome, "No space left", code=1)
    sandbox.assert_untouched(before)


def test_compare_plants_json_onto_a_full_disk_says_so(sandbox, mounts):
    disk = full_disk(sandbox, mounts, free=0)
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "compare-plants", "base.yaml", "--plant", "kinematic", "--json", disk / "c.json",
        budget=RUN,
    )  # fmt: skip
    assert_refused(outcome, "No space left", code=1)
    sandbox.assert_untouched(before)


# --- A read-only disk ----------------------------------------------------------------------


@pytest.fixture
def read_only_disk(sandbox, mounts) -> Path:
    """A read-only tmpfs holding an earlier run's results in ``prev``."""
    disk = mounts.tmpfs(sandbox.root / "ro", "8m")
    shutil.copytree(sandbox.work / "prev", disk / "prev")
    mounts.read_only(disk)
    return disk


def test_a_run_onto_a_read_only_disk_is_refused_before_it_starts(sandbox, read_only_disk):
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", read_only_disk / "res")
    assert_refused(outcome, "--out", str(read_only_disk / "res"), "Read-only")
    sandbox.assert_untouched(before)


def test_a_forced_run_onto_a_read_only_disk_is_refused_and_keeps_the_results(
    sandbox, read_only_disk
):
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", read_only_disk / "prev", "--force")
    assert_refused(outcome, "--out", str(read_only_disk / "prev"))
    sandbox.assert_untouched(before)


def test_a_diagram_onto_a_read_only_disk_is_refused_naming_it(sandbox, read_only_disk):
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagram", "base.yaml", "--out", read_only_disk / "graph.dot")
    line = assert_refused(outcome, str(read_only_disk / "graph.dot"))
    assert ".tmp" not in line, line
    sandbox.assert_untouched(before)


def test_a_sweep_onto_a_read_only_disk_is_refused(sandbox, read_only_disk):
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "sweep.yaml", "--out", read_only_disk / "s.csv")
    assert_refused(outcome, "--out", str(read_only_disk / "s.csv"))
    sandbox.assert_untouched(before)


def test_compare_onto_a_read_only_disk_is_refused_before_any_run(sandbox, read_only_disk):
    before = sandbox.snapshot()
    outcome = sandbox.cli("compare", "base.yaml", "--out", read_only_disk / "cmp")
    assert_refused(outcome, "--out", str(read_only_disk / "cmp"))
    sandbox.assert_untouched(before)


def test_bench_avoidance_onto_a_read_only_disk_is_refused_before_any_run(sandbox, read_only_disk):
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "bench", "avoidance", "--runs", "1", "--workers", "1", "--base", "base.yaml",
        "--out", read_only_disk / "av",
    )  # fmt: skip
    assert_refused(outcome, "--out", str(read_only_disk / "av"))
    sandbox.assert_untouched(before)


def test_compare_plants_json_onto_a_read_only_disk_is_refused(sandbox, read_only_disk):
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "compare-plants", "base.yaml", "--plant", "kinematic", "--json", read_only_disk / "c.json"
    )
    assert_refused(outcome, "--json", str(read_only_disk / "c.json"))
    sandbox.assert_untouched(before)


# --- Symbolic links ------------------------------------------------------------------------


def test_out_as_a_link_to_an_empty_folder_writes_through_it_or_is_refused(sandbox):
    (sandbox.elsewhere / "results").mkdir()
    (sandbox.work / "link").symlink_to(sandbox.elsewhere / "results")
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "link", "--no-replay", budget=RUN)
    assert_answered(outcome)
    if outcome.code == 2:
        assert_refused(outcome, "--out", "link")
        sandbox.assert_untouched(before)
        return
    assert_done(outcome)
    assert os.readlink(sandbox.work / "link") == str(sandbox.elsewhere / "results")
    assert (sandbox.elsewhere / "results" / "metrics.json").is_file()


def test_out_as_a_dangling_link_is_refused_before_any_work(sandbox):
    (sandbox.work / "dangling").symlink_to(sandbox.elsewhere / "nowhere")
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "dangling", "--no-replay")
    assert_refused(outcome, "--out", "dangling")
    sandbox.assert_untouched(before)


@pytest.mark.slow
def test_out_as_a_link_to_a_file_is_refused(sandbox):
    (sandbox.work / "link").symlink_to(sandbox.elsewhere / "keep.txt")
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "link", "--force")
    assert_refused(outcome, "--out", "link")
    sandbox.assert_untouched(before)


def test_out_as_a_link_to_a_folder_of_the_users_is_refused_without_force(sandbox):
    (sandbox.work / "link").symlink_to(sandbox.elsewhere)
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "link")
    assert_refused(outcome, "--out", "link")
    sandbox.assert_untouched(before)


def test_out_below_a_linked_folder_writes_into_the_real_folder(sandbox):
    (sandbox.work / "linked").symlink_to(sandbox.elsewhere)
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "base.yaml", "--out", "linked/res", "--no-replay", budget=RUN)
    assert_done(outcome)
    assert {path.split("/")[0] for path in sandbox.changes_since(before)} == {"elsewhere"}
    assert json.loads((sandbox.elsewhere / "res" / "metrics.json").read_text())["steps"] == 5


def test_a_sweep_through_a_link_to_the_users_file_leaves_it_untouched(sandbox):
    (sandbox.work / "link.csv").symlink_to(sandbox.work / "notes.txt")
    before = sandbox.snapshot()
    outcome = sandbox.cli("sweep", "sweep.yaml", "--out", "link.csv", "--workers", "1")
    assert_refused(outcome, "link.csv")
    sandbox.assert_untouched(before)


def test_diagram_onto_a_link_to_the_users_file_is_refused(sandbox):
    (sandbox.work / "link.dot").symlink_to(sandbox.elsewhere / "keep.txt")
    before = sandbox.snapshot()
    outcome = sandbox.cli("diagram", "base.yaml", "--out", "link.dot")
    assert_refused(outcome, "link.dot")
    sandbox.assert_untouched(before)


def test_compare_plants_json_onto_a_link_is_refused(sandbox):
    (sandbox.work / "link.json").symlink_to(sandbox.elsewhere / "keep.txt")
    before = sandbox.snapshot()
    outcome = sandbox.cli(
        "compare-plants", "base.yaml", "--plant", "kinematic", "--json", "link.json", budget=RUN
    )
    assert_refused(outcome, "--json", "link.json")
    sandbox.assert_untouched(before)


# --- Mount points and other devices --------------------------------------------------------


def test_a_run_into_an_empty_mount_point_succeeds(sandbox, mounts):
    volume = mounts.tmpfs(sandbox.root / "volume", "16m")
    outcome = sandbox.cli("run", "base.yaml", "--out", volume, "--no-replay", budget=RUN)
    assert_done(outcome)
    assert json.loads((volume / "metrics.json").read_text())["steps"] == 5


def test_a_forced_run_into_a_mount_point_replaces_the_results(sandbox, mounts):
    volume = mounts.tmpfs(sandbox.root / "volume", "16m")
    shutil.copytree(sandbox.work / "prev", volume, dirs_exist_ok=True)
    (volume / "mine.txt").write_text("the user's\n", encoding="utf-8")
    outcome = sandbox.cli(
        "run", "base.yaml", "--out", volume, "--force", "--steps", "4", "--no-replay", budget=RUN
    )
    assert_done(outcome)
    assert json.loads((volume / "metrics.json").read_text())["steps"] == 4
    assert (volume / "mine.txt").read_text(encoding="utf-8") == "the user's\n"


def test_a_run_into_a_folder_on_another_device_succeeds(sandbox, mounts):
    volume = mounts.tmpfs(sandbox.root / "volume", "16m")
    outcome = sandbox.cli("run", "base.yaml", "--out", volume / "res", "--no-replay", budget=RUN)
    assert_done(outcome)
    assert sorted(p.name for p in volume.iterdir()) == ["res"]


def test_a_diagram_onto_another_device_succeeds_without_mounting(sandbox):
    shm = Path("/dev/shm")
    if not shm.is_dir() or os.stat(shm).st_dev == os.stat(sandbox.root).st_dev:
        pytest.skip("no /dev/shm on another device than the sandbox")
    folder = Path(tempfile.mkdtemp(dir=shm, prefix="usv-drake-hostile-"))
    try:
        outcome = sandbox.cli("diagram", "base.yaml", "--out", folder / "graph.dot", budget=RUN)
        assert_done(outcome)
        assert (folder / "graph.dot").read_text(encoding="utf-8").startswith("digraph")
    finally:
        shutil.rmtree(folder)
