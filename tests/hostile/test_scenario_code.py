"""A scenario file is data: naming code in it never makes a command import or run anything.

A controller named by import path (``controller: module:ATTR``) is a plug-in's only when
the user loaded that module outside the file: ``--plugin`` on the command line, or an
installed entry point. Each case plants code that would leave a mark (a file, a line on
standard output) if it ran, and checks that no mark appears.
"""

from .support import QUICK, assert_done, assert_refused

#: A module that, imported, leaves a file beside itself and defines a pair (of the paper's
#: controllers, so a run with it is a real run).
MARKING_MODULE = """\
from pathlib import Path

from usv_drake import CONTROLLERS, ControllerPair

Path(__file__).with_name("{mark}").write_text("imported\\n")
PAIR = ControllerPair(
    name="{name}", leader=CONTROLLERS["paper"].leader, follower=CONTROLLERS["paper"].follower
)
"""

#: What ``import this`` prints first: the standard library's module with import-time output.
ZEN = "Beautiful is better than ugly"


def _marking_scenario(sandbox, folder: str, module: str, mark: str) -> str:
    """A scenario in ``folder`` naming ``module:PAIR``, with that module beside it."""
    sandbox.write(f"{folder}/{module}.py", MARKING_MODULE.format(mark=mark, name=folder))
    sandbox.scenario(f"{folder}/s.yaml", f'controller: "{module}:PAIR"')
    return f"{folder}/s.yaml"


def test_a_module_beside_the_scenario_is_not_imported_by_validate(sandbox):
    path = _marking_scenario(sandbox, "shared", "mine", "MARK")
    before = sandbox.snapshot()
    outcome = sandbox.cli("validate", path)
    line = assert_refused(outcome, "controller", "mine", "--plugin")
    assert "never imports code" in line
    assert not (sandbox.work / "shared" / "MARK").exists()
    sandbox.assert_untouched(before)


def test_a_module_in_the_working_folder_is_not_imported_by_run(sandbox):
    sandbox.write("mine.py", MARKING_MODULE.format(mark="MARK", name="here"))
    sandbox.scenario("s.yaml", 'controller: "mine:PAIR"')
    before = sandbox.snapshot()
    outcome = sandbox.cli("run", "s.yaml", "--out", "res")
    assert_refused(outcome, "controller", "mine")
    assert not (sandbox.work / "MARK").exists()
    sandbox.assert_untouched(before)


def test_a_lone_scenario_cannot_run_a_standard_library_module(sandbox):
    sandbox.scenario("zen.yaml", 'controller: "this:x"')
    before = sandbox.snapshot()
    outcome = sandbox.cli("validate", "zen.yaml")
    assert_refused(outcome, "controller", "this")
    assert ZEN not in outcome.out and ZEN not in outcome.err
    sandbox.assert_untouched(before)


def test_a_lone_scenario_cannot_run_a_modules_main(sandbox):
    # venv's __main__ creates a virtual environment in the working folder when imported.
    sandbox.scenario("venv.yaml", 'controller: "venv.__main__:x"')
    before = sandbox.snapshot()
    outcome = sandbox.cli("validate", "venv.yaml")
    assert_refused(outcome, "controller", "venv.__main__")
    sandbox.assert_untouched(before)


def test_the_standard_library_is_never_a_plugin(sandbox):
    before = sandbox.snapshot()
    outcome = sandbox.cli("validate", "base.yaml", "--plugin", "this")
    assert_refused(outcome, "--plugin", "standard library")
    assert ZEN not in outcome.out
    sandbox.assert_untouched(before)


def test_a_dependency_is_never_a_plugin(sandbox):
    before = sandbox.snapshot()
    for module in ("numpy", "pydrake.all", "usv_drake.cli"):
        assert_refused(sandbox.cli("validate", "base.yaml", "--plugin", module), "--plugin", module)
    sandbox.assert_untouched(before)


def test_a_file_named_like_a_dependency_is_never_a_plugin(sandbox):
    sandbox.write("yaml.py", "raise SystemExit('ran')\n")
    before = sandbox.snapshot()
    outcome = sandbox.cli("validate", "base.yaml", "--plugin", "yaml.py")
    assert_refused(outcome, "--plugin", "yaml")
    sandbox.assert_untouched(before)


def test_a_plugin_named_on_the_command_line_is_run_by_choice(sandbox):
    path = _marking_scenario(sandbox, "mine_here", "mine", "MARK")
    outcome = sandbox.cli("validate", path, "--plugin", "mine_here/mine.py", budget=QUICK)
    assert_done(outcome)
    assert (sandbox.work / "mine_here" / "MARK").exists()


def test_two_folders_with_one_module_name_are_refused_not_mixed_up(sandbox):
    first = _marking_scenario(sandbox, "a", "mine", "MARK")
    _marking_scenario(sandbox, "b", "mine", "MARK")
    outcome = sandbox.cli("validate", first, "--plugin", "a/mine.py", "--plugin", "b/mine.py")
    line = assert_refused(outcome, "--plugin", "mine", "one import name is one module")
    assert "a/mine.py" in line and "b/mine.py" in line
    assert not (sandbox.work / "b" / "MARK").exists()


def test_a_plugin_that_fails_to_import_is_one_line(sandbox):
    sandbox.write("broken.py", "raise RuntimeError('half written')\n")
    sandbox.write("exits.py", "raise SystemExit(0)\n")
    before = sandbox.snapshot()
    line = assert_refused(sandbox.cli("validate", "base.yaml", "--plugin", "broken.py"), "--plugin")
    assert "half written" in line
    assert_refused(sandbox.cli("validate", "base.yaml", "--plugin", "exits.py"), "--plugin")
    assert_refused(sandbox.cli("validate", "base.yaml", "--plugin"), "--plugin", "MODULE")
    assert_refused(sandbox.cli("validate", "base.yaml", "--plugin", "no_such_mod"), "no_such_mod")
    assert_refused(sandbox.cli("validate", "base.yaml", "--plugin", "a b"), "--plugin")
    sandbox.assert_untouched(before)


def test_an_import_path_in_a_plugin_needs_the_plugin(sandbox):
    # Installed or named, a plug-in's module is trusted; its siblings are not.
    path = _marking_scenario(sandbox, "lab", "mine", "MARK")
    sandbox.write("lab/other.py", MARKING_MODULE.format(mark="OTHER", name="other"))
    sandbox.scenario("lab/t.yaml", 'controller: "other:PAIR"')
    outcome = sandbox.cli("validate", "lab/t.yaml", "--plugin", "lab/mine.py")
    assert_refused(outcome, "controller", "other")
    assert not (sandbox.work / "lab" / "OTHER").exists()
    assert_done(sandbox.cli("validate", path, "--plugin", "lab/mine.py"))
