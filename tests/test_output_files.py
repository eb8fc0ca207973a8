"""Output files and folders follow the umask, and there is one atomic writer."""

import os
import stat

import pytest
from matplotlib.figure import Figure

from usv_drake.cli import main
from usv_drake.outputs.destination import output_folder
from usv_drake.outputs.figures import save_figure
from usv_drake.outputs.files import MANIFEST, atomic_file, write_atomically

from .conftest import SCENARIOS


@pytest.fixture(params=[0o022, 0o027], ids=["umask022", "umask027"])
def umask(request):
    previous = os.umask(request.param)
    yield request.param
    os.umask(previous)


@pytest.fixture
def group_only_umask():
    previous = os.umask(0o027)  # not the usual 022, so a hard-coded 0644 would show
    yield 0o027
    os.umask(previous)


def mode(path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_a_run_writes_files_and_its_folder_as_the_umask_says(tmp_path, group_only_umask, capsys):
    umask = group_only_umask
    out = tmp_path / "shared" / "paper"
    run = ["run", str(SCENARIOS / "paper_reference.yaml"), "--out", str(out), "--steps", "3"]
    assert main([*run, "--no-replay"]) == 0
    capsys.readouterr()
    files = sorted(out.iterdir())
    assert {p.name for p in files} >= {MANIFEST, "trajectory.csv", "metrics.json", "diagram.dot"}
    assert any(p.suffix == ".png" for p in files) and any(p.suffix == ".svg" for p in files)
    for path in files:
        assert mode(path) == 0o666 & ~umask, path.name
    for folder in (out, out.parent):
        assert mode(folder) == 0o777 & ~umask, folder


def test_every_writer_goes_through_the_one_atomic_file(tmp_path, umask):
    write_atomically(tmp_path / "a" / "text.txt", "é\n")
    write_atomically(tmp_path / "a" / "bytes.bin", b"\x00\x01")
    save_figure(Figure(), tmp_path / "a" / "figure.png")
    with output_folder(tmp_path / "b") as staging:
        write_atomically(staging / "inside.txt", "x")
    with output_folder(tmp_path / "b", force=True) as staging:  # replaces the earlier run's
        write_atomically(staging / "inside.txt", "y")
    assert (tmp_path / "a" / "text.txt").read_bytes() == "é\n".encode()
    assert (tmp_path / "a" / "bytes.bin").read_bytes() == b"\x00\x01"
    assert (tmp_path / "b" / "inside.txt").read_text() == "y"
    written = [*(tmp_path / "a").iterdir(), *(tmp_path / "b").iterdir()]
    assert len(written) == 5 and {mode(p) for p in written} == {0o666 & ~umask}
    assert mode(tmp_path / "b") == 0o777 & ~umask


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "metrics.json"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_file(target) as stream:
            stream.write("half")
            raise RuntimeError("interrupted")
    assert target.read_text() == "old" and list(tmp_path.iterdir()) == [target]
