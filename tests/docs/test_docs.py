"""The documentation against the code: every `attractor ...` command line that README.md
and docs/ show exists in the parser, flag by flag; every relative link resolves; the
generated references are what `attractor docs` renders; the README stays short."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from shared.cli import reference
from shared.cli.commands import docs as docs_command
from shared.cli.main import build_parser

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
README_LINES = 300
# A page whose links are written from the repository's root: the table README.md pastes.
ROOT_RELATIVE = {ROOT / "docs" / "results" / "summary.md"}

FENCE = re.compile(r"^```.*?$(.*?)^```", re.MULTILINE | re.DOTALL)
SPAN = re.compile(r"`([^`\n]+)`")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
EDGES = "[](){}<>,;:.'\"`"  # around a word in prose or a usage line
TRIM = "[](),;:.'\"`"  # the same, but `<service>` stays a placeholder


def command_lines(text: str) -> list[str]:
    """Every command line starting with `attractor` in code blocks and code spans; a block's
    indented lines after such a line continue it (a usage wrapped over several lines)."""
    found: list[str] = []
    for block in FENCE.findall(text):
        current: list[str] | None = None
        for line in block.splitlines():
            bare = line.split(" #", 1)[0].rstrip().rstrip("\\&").rstrip()
            if bare.lstrip().startswith("attractor "):
                if current:
                    found.append(" ".join(current))
                current = [bare.strip()]
            elif current is not None and line.startswith((" ", "\t")) and bare.strip():
                current.append(bare.strip())
            else:
                if current:
                    found.append(" ".join(current))
                current = None
        if current:
            found.append(" ".join(current))
    outside = FENCE.sub("", text)
    found += [span.strip() for span in SPAN.findall(outside) if span.startswith("attractor ")]
    return found


def problems(line: str, parser) -> list[str]:
    """What in `line` the parser does not have: a command, or a flag of that command."""
    words = line.split()[1:]
    alternatives = [[]]  # command paths (`attractor trainer|controller` names two)
    rest = words
    for i, word in enumerate(words):
        names = word.strip(EDGES).split("|")
        children = [reference.subcommands(reference.find(parser, p)) for p in alternatives]
        if all(n in c for n in names for c in children) and all(names):
            alternatives = [[*p, n] for p in alternatives for n in names]
            continue
        if word.startswith("--") or not re.fullmatch(r"[a-z][a-z0-9-]*", word.strip(TRIM)):
            rest = words[i:]
            break
        if all(not c for c in children):  # a leaf: the rest are values
            rest = words[i:]
            break
        return [f"`attractor {' '.join(alternatives[0] + [word])}`: no such command"]
    else:
        rest = []
    found: list[str] = []
    for word in rest:
        for option in re.findall(r"--[a-z][a-z0-9-]*", word.split("=", 1)[0]):
            parsers = [reference.find(parser, p) for p in alternatives]
            known = set().union(*(_flags_below(p) for p in parsers))
            if option not in known:
                found.append(f"`attractor {' '.join(alternatives[0])}` has no {option}")
    return found


def _flags_below(parser) -> set[str]:
    """The parser's flags; for a command with subcommands (a placeholder in its place,
    `attractor bench NAME --quick`), also those of any of its subcommands."""
    flags = reference.flags(parser)
    for child in reference.subcommands(parser).values():
        flags |= _flags_below(child)
    return flags


@pytest.fixture(scope="module")
def parser():
    with reference.clean_environment():
        return build_parser()


def test_the_helper_finds_commands_and_flags(parser) -> None:
    text = (
        "Run `attractor fit demos.csv --out m.json` or\n"
        "```\nattractor controller --robot katana \\\n    --model-file M.json &  # here\n"
        "attractor bench lasa [--quick] [--shapes A,B]\n```\n"
        "then `attractor trainer|viewer --log-level INFO`."
    )
    lines = command_lines(text)
    assert lines == [
        "attractor controller --robot katana --model-file M.json",
        "attractor bench lasa [--quick] [--shapes A,B]",
        "attractor fit demos.csv --out m.json",
        "attractor trainer|viewer --log-level INFO",
    ]
    assert all(problems(line, parser) == [] for line in lines)
    assert problems("attractor fit d.csv --no-such-flag", parser) == [
        "`attractor fit` has no --no-such-flag"
    ]
    assert problems("attractor bench nothing --quick", parser) == [
        "`attractor bench nothing`: no such command"
    ]
    assert problems("attractor replay run.mcap --rate 2", parser) == []
    assert problems("attractor bench NAME --quick", parser) == []


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_command_line_shown_exists(page: Path, parser) -> None:
    text = page.read_text(encoding="utf-8")
    found = [p for line in command_lines(text) for p in problems(line, parser)]
    assert not found, "\n".join(found)


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(page: Path) -> None:
    text = SPAN.sub("", FENCE.sub("", page.read_text(encoding="utf-8")))
    missing = []
    for target in LINK.findall(text):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
            continue  # a URL, or an anchor on the same page
        base = ROOT if page in ROOT_RELATIVE else page.parent
        path = (base / target.split("#", 1)[0]).resolve()
        if not path.exists():
            missing.append(target)
    assert not missing, f"{page.relative_to(ROOT)}: no such file: {', '.join(missing)}"


def test_the_generated_references_are_current(capsys) -> None:
    args = build_parser().parse_args(["docs", "--check", "--out", str(ROOT / "docs")])
    assert args.handler(args) == 0, capsys.readouterr().out


def test_docs_check_fails_on_a_stale_file_and_docs_writes_it(tmp_path: Path, capsys) -> None:
    parser = build_parser()
    write = parser.parse_args(["docs", "--out", str(tmp_path)])
    check = parser.parse_args(["docs", "--check", "--out", str(tmp_path)])
    assert write.handler(write) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "cli-reference.md",
        "openapi.json",
        "rest.md",
    ]
    for name in docs_command.render_all():
        assert (
            (tmp_path / name)
            .read_text(encoding="utf-8")
            .lstrip("{\n ")
            .startswith(
                (
                    "<!-- Generated by `attractor docs`",
                    '"x-generated-by": "Generated by `attractor docs`',
                )
            )
        )
    assert check.handler(check) == 0
    (tmp_path / "rest.md").write_text("edited\n", encoding="utf-8")
    capsys.readouterr()
    assert check.handler(check) == 1
    out, err = capsys.readouterr()
    assert "rest.md" in out and "rest.md" in err


def test_the_cli_reference_lists_every_command_and_flag(parser) -> None:
    page = (ROOT / "docs" / "cli-reference.md").read_text(encoding="utf-8")
    for command in reference.commands(parser)[1:]:
        assert f"\n{'#' * min(len(command.path) + 1, 4)} {command.name}\n" in page
        for argument in command.arguments:
            if argument.variable:
                assert f"`{argument.variable}`" in page


def test_the_readme_is_short() -> None:
    lines = (ROOT / "README.md").read_text(encoding="utf-8").count("\n")
    assert lines < README_LINES, f"README.md has {lines} lines"


def test_the_readme_results_table_is_the_generated_summary() -> None:
    summary = (ROOT / "docs" / "results" / "summary.md").read_text(encoding="utf-8")
    table = "\n".join(line for line in summary.splitlines() if line.startswith("|"))
    assert table in (ROOT / "README.md").read_text(encoding="utf-8"), (
        "README.md's results table is not docs/results/summary.md's: paste it again"
    )
