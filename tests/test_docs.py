"""The README and docs/ agree with the command line and the Python API they describe."""

import contextlib
import io
import re
import subprocess
import sys
from functools import cache
from pathlib import Path

import pytest

from usv_drake.cli import main

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]


@cache
def help_text(*command: str) -> str:
    """What ``usv-drake COMMAND --help`` prints."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out), pytest.raises(SystemExit) as exit_:
        main([*command, "--help"])
    assert exit_.value.code == 0
    return out.getvalue()


def subcommands(*command: str) -> list[str]:
    """The subcommands ``usv-drake COMMAND --help`` lists in its ``{a,b,c}`` choice."""
    usage = help_text(*command)
    return re.search(r"\{([a-z,-]+)\}", usage).group(1).split(",")


def nested(command: str) -> bool:
    """Whether ``usv-drake COMMAND`` is a group of subcommands (``bench``, ``fidelity``)."""
    return re.match(rf"usage: usv-drake {command} \[-h\] \{{", help_text(command)) is not None


def code_blocks(page: Path) -> list[str]:
    return re.findall(r"```[a-z]*\n(.*?)```", page.read_text(encoding="utf-8"), re.S)


def documented_commands() -> list[tuple[Path, str]]:
    """Every ``usv-drake ...`` line of a code block in the README and docs/."""
    found = []
    for page in PAGES:
        for block in code_blocks(page):
            for line in block.replace("\\\n", " ").splitlines():
                line = line.removeprefix("$ ").strip()
                if line.startswith("usv-drake "):
                    found.append((page, line))
    return found


def test_the_readme_lists_every_command_on_a_line_of_its_own():
    text = README.read_text(encoding="utf-8")
    commands = subcommands()
    assert len(commands) >= 8
    for command in commands:
        if nested(command):  # a command of commands: each gets its own line
            for sub in subcommands(command):
                assert re.search(rf"^usv-drake {command} {sub}\b", text, re.M), f"{command} {sub}"
        else:
            assert re.search(rf"^usv-drake {command}\b", text, re.M), command


def test_every_documented_option_is_an_option_of_its_command():
    lines = documented_commands()
    assert len(lines) > 20
    commands = subcommands()
    for page, line in lines:
        words = line.split()
        command = [words[1]]
        assert command[0] in commands, f"{page.name}: {line}"
        if nested(command[0]):
            command.append(words[2])
        code = line.split("#")[0]
        options = set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", code)) - {"--help", "--debug"}
        usage = help_text(*command)
        for option in options:
            assert re.search(rf"(?<![\w-]){option}\b", usage), (
                f"{page.name}: {option} is not an option of usv-drake {' '.join(command)}"
            )


def test_the_readme_fits_in_250_lines_and_keeps_the_two_commands():
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    assert "make run" in text and "make test" in text


def test_the_readme_python_example_runs():
    (example,) = [b for b in code_blocks(README) if "add_fleet(" in b]
    done = subprocess.run(
        [sys.executable, "-c", example], capture_output=True, text=True, cwd=ROOT, timeout=600
    )
    assert done.returncode == 0, done.stderr
