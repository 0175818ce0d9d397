"""The commands of the docs' code blocks, found and run as a user would run them.

A code block is a fenced block (not `yaml`, `json` or `text`) or an indented one. A line of it is a
command when its first word (after an optional `$ `) is a program in PROGRAMS and its second
word does not end in `:` (`pronav demo: ...` is output). Markers, written in the line so that a
reader sees them, say how it is run:
- `[not run: REASON]`: not run, for the reason given (on a line of its own at the top of a
  block, `# [not run: REASON]`, for every command of the block);
- `[exit: N]`: the documented exit status is N (otherwise 0);
- `[runs until Ctrl-C]`: started; once it printed a line (it is up) and UNTIL_CTRL_C_SECONDS more,
  sent SIGINT; it must stop
  cleanly (CTRL_C_STATUSES).
A command with a placeholder (a word in capitals such as WORLD.yaml, tcp://HOST:8786) is a
synopsis: `PROGRAM [SUBCOMMAND] --help` runs instead and must list every `--option` of the line.
Otherwise the optional parts `[...]` are dropped and the rest runs, its bracketed options checked
against --help the same way. Every command of a page runs in order in one scratch folder (the
repository's files linked into it, `bags/` a fresh folder with the reference bags), with .venv/bin
first on PATH; any run fails on a traceback or an exit status other than the documented one,
or when a number of the output shown under the command (in its block) is not one it printed.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import os
import re
import shlex
import signal
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from pronav_ros.cli import main

ROOT = Path(__file__).resolve().parents[2]
PAGES = ("README.md", *sorted(f"docs/{page.name}" for page in (ROOT / "docs").glob("*.md")))
"""Every page whose code blocks are checked: README.md and docs/*.md."""
PROGRAMS = frozenset({"pronav", "make", "python", "ros2", "rviz2", "colcon", "cd", "rosdep"})
"""First words that make a code line a command (also any `.venv/bin/...`)."""
LIVE = re.compile(r"^(make demo|pronav demo|\.venv/bin/(simulator|controller|recorder|viewer))\b")
"""Commands that start nodes over DDS (test/ros runs the pages that hold one)."""
NOT_RUN = re.compile(r"\[not run: ([^\]]+)\]")
EXIT = re.compile(r"\[exit: (\d+)\]")
UNTIL_CTRL_C = "[runs until Ctrl-C]"
UNTIL_CTRL_C_STARTUP = 60.0
"""Wall seconds for a `[runs until Ctrl-C]` command to print its first line (it is up)."""
UNTIL_CTRL_C_SECONDS = 2.0
"""Wall seconds it runs after its first line before Ctrl-C."""
CTRL_C_STATUSES = {0, 130, -signal.SIGINT}
"""A clean stop on Ctrl-C: 0, or the status of SIGINT (a program that lets the signal end it)."""
PLACEHOLDER = re.compile(r"(?<![-\w])[A-Z][A-Z0-9_]+\b")
OPTIONAL = re.compile(r"\[[^\[\]]*\]")
OPTION = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")
COMMAND_TIMEOUT = 240.0
"""Wall seconds a command may take (a `pronav demo` at real time takes about 40)."""
TRACEBACK = "Traceback (most recent call last)"
NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


@dataclass(frozen=True)
class DocCommand:
    """A command line of a page's code block and how the docs say it is run."""

    page: str
    line: int
    text: str  # as written, markers and comment included
    command: str  # the shell command, without `$ `, comment and markers
    skip: str | None  # the reason it is not run
    exit_status: int
    until_ctrl_c: bool
    shown: tuple[str, ...] = ()  # the output the page shows under it, in the same block

    @property
    def synopsis(self) -> bool:
        return PLACEHOLDER.search(self.command) is not None

    @property
    def live(self) -> bool:
        return LIVE.match(self.command) is not None

    def __str__(self) -> str:
        return f"{self.page}:{self.line}: {self.command}"


def _is_command(text: str) -> bool:
    words = text.removeprefix("$ ").split()
    if not words or (len(words) > 1 and words[1].endswith(":")):
        return False
    return words[0] in PROGRAMS or words[0].startswith(".venv/bin/")


def _shell_part(text: str) -> str:
    """The command without `$ `, its trailing comment and markers."""
    text = text.removeprefix("$ ")
    for index, char in enumerate(text):
        if char == "#" and (index == 0 or text[index - 1] == " "):
            text = text[:index]
            break
    return NOT_RUN.sub("", EXIT.sub("", text.replace(UNTIL_CTRL_C, ""))).strip()


def code_blocks(page: str) -> list[list[tuple[int, str]]]:
    """The page's shell code blocks: each a list of (line number, text without indent)."""
    blocks: list[list[tuple[int, str]]] = []
    block: list[tuple[int, str]] | None = None
    fence: str | None = None
    previous_blank = True
    for number, line in enumerate((ROOT / page).read_text().splitlines(), start=1):
        if fence is not None:
            if line.startswith("```"):
                if fence not in ("yaml", "json", "text") and block:
                    blocks.append(block)
                fence, block = None, None
            elif block is not None:
                block.append((number, line))
            continue
        if line.startswith("```"):
            fence, block = line[3:].strip(), []
            continue
        if line.startswith("    ") and (previous_blank or block is not None):
            if block is None:
                block = []
            block.append((number, line[4:]))
            previous_blank = False
            continue
        if block is not None:  # a line that is not indented, or a blank one, ends the block
            blocks.append(block)
            block = None
        previous_blank = not line.strip()
    if block:
        blocks.append(block)
    return blocks


def page_commands(page: str) -> list[DocCommand]:
    """Every command of the page's code blocks, in order."""
    commands: list[DocCommand] = []
    for block in code_blocks(page):
        first = block[0][1].strip()
        block_skip = NOT_RUN.search(first) if first.startswith("#") else None
        in_block = len(commands)
        for number, text in block:
            stripped = text.strip()
            if not _is_command(stripped):
                if len(commands) > in_block and stripped and not stripped.startswith("#"):
                    last = commands[-1]
                    commands[-1] = dataclasses.replace(last, shown=(*last.shown, stripped))
                continue
            skip = NOT_RUN.search(stripped) or block_skip
            status = EXIT.search(stripped)
            commands.append(
                DocCommand(
                    page=page,
                    line=number,
                    text=stripped,
                    command=_shell_part(stripped),
                    skip=None if skip is None else skip.group(1).strip(),
                    exit_status=0 if status is None else int(status.group(1)),
                    until_ctrl_c=UNTIL_CTRL_C in stripped,
                )
            )
    return commands


def scratch_folder(folder: Path) -> Path:
    """A folder to run a page's commands in: the repository's files linked, `bags/` a fresh
    folder holding the reference bags (linked), so that outputs stay out of the repository."""
    for entry in ROOT.iterdir():
        if entry.name in (".git", "bags") or entry.name.startswith((".pytest", ".mypy", ".ruff")):
            continue
        (folder / entry.name).symlink_to(entry)
    (folder / "bags").mkdir()
    (folder / "bags" / "reference").symlink_to(ROOT / "bags" / "reference")
    return folder


def environment() -> dict[str, str]:
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    env["PATH"] = f"{ROOT / '.venv' / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    return env


def _help_of(command: str, cwd: Path) -> str:
    """`--help` of the program and subcommand the command names (the words before the first
    option or argument that is not a name)."""
    words = shlex.split(command.replace("$(nproc)", "2"))
    head = [words[0]]
    if words[0].endswith("python") and words[1:2] == ["-m"]:
        head += words[1:3]
    elif len(words) > 1 and re.fullmatch(r"[a-z][a-z-]*", words[1]):
        head.append(words[1])
    if Path(head[0]).name == "pronav" and len(head) > 1:
        return _pronav_help(head[1])
    finished = subprocess.run(
        [*head, "--help"],
        cwd=cwd,
        env=environment(),
        capture_output=True,
        text=True,
        timeout=COMMAND_TIMEOUT,
        check=False,
    )
    assert finished.returncode == 0, f"{' '.join(head)} --help: {finished.stderr}"
    return finished.stdout


def _pronav_help(command: str) -> str:
    """`pronav COMMAND --help`, in this process (the parser the console script builds)."""
    shown = io.StringIO()
    with contextlib.redirect_stdout(shown), contextlib.suppress(SystemExit):
        main([command, "--help"])
    return shown.getvalue()


def check_options(doc: DocCommand, cwd: Path) -> None:
    """Every `--option` of the line (also in its optional parts) is one its --help lists."""
    options = set(OPTION.findall(doc.command)) - {"--ros-args", "--help"}
    if not options:
        return
    listed = set(OPTION.findall(_help_of(doc.command, cwd)))
    missing = sorted(options - listed)
    assert not missing, f"{doc}: {missing} not in its --help"


def run_command(doc: DocCommand, cwd: Path) -> str:
    """Run one documented command in `cwd` (module doc); its output, for the failure message."""
    check_options(doc, cwd)
    if doc.synopsis:
        return ""
    command = OPTIONAL.sub("", OPTIONAL.sub("", doc.command)).strip()
    process = subprocess.Popen(
        command,
        shell=True,
        cwd=cwd,
        env=environment(),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    lines: list[str] = []
    assert process.stdout is not None
    reader = threading.Thread(target=lambda: lines.extend(process.stdout or ()), daemon=True)
    reader.start()
    try:
        if doc.until_ctrl_c:
            deadline = time.monotonic() + UNTIL_CTRL_C_STARTUP
            while not lines and process.poll() is None and time.monotonic() < deadline:
                time.sleep(0.1)
            time.sleep(UNTIL_CTRL_C_SECONDS)  # up: it said something; now let it run a while
            assert process.poll() is None, f"{doc}: ended before Ctrl-C\n{''.join(lines)}"
            os.killpg(process.pid, signal.SIGINT)
        process.wait(timeout=COMMAND_TIMEOUT)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
        reader.join(timeout=10.0)
    output = "".join(lines)
    shown = f"{doc}\n{output[-3000:]}"
    assert TRACEBACK not in output, shown
    expected = CTRL_C_STATUSES if doc.until_ctrl_c else {doc.exit_status}
    assert process.returncode in expected, f"exit status {process.returncode}: {shown}"
    check_shown_output(doc, output)
    return output


def check_shown_output(doc: DocCommand, output: str) -> None:
    """Every number of the output the page shows under the command is one the command prints
    (rounded as the page rounds it): a changed result fails until the page says it."""
    printed = NUMBER.findall(output)
    for line in doc.shown:
        for number in NUMBER.findall(line):
            decimals = len(number.partition(".")[2])
            assert any(f"{float(value):.{decimals}f}" == number for value in printed), (
                f"{doc}: the page shows {number} ({line!r}), the command printed:\n{output}"
            )


__all__ = [
    "PAGES",
    "DocCommand",
    "check_options",
    "check_shown_output",
    "code_blocks",
    "page_commands",
    "run_command",
    "scratch_folder",
]
