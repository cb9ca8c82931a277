"""The docs say what the code does: tables are compared, examples are run."""

from __future__ import annotations

import doctest
import re

import pytest

from gridnav.heuristics import ALIASES, HEURISTICS

from conftest import ROOT


def test_contract_heuristic_table_matches_the_code():
    text = (ROOT / "docs" / "contract.md").read_text()
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        m = re.fullmatch(r"`(\w+)`(?: \(`(\w+)`\))?", cells[0])
        if m and m.group(1) in HEURISTICS and len(cells) == 6:
            rows[m.group(1)] = ([c.strip("*") for c in cells[2:]], m.group(2))
    assert set(rows) == set(HEURISTICS)
    for name, (cells, alias) in rows.items():
        info = HEURISTICS[name]
        expected = [info.admissible[4], info.consistent[4], info.admissible[8], info.consistent[8]]
        assert [c == "yes" for c in cells] == expected, name
        if alias:
            assert ALIASES[alias] == name


def test_contract_algorithm_table_matches_the_registry():
    from gridnav.registry import ALGORITHMS

    text = (ROOT / "docs" / "contract.md").read_text()
    rows = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        m = re.fullmatch(r"`(\w+)`", cells[0])
        if m and m.group(1) in ALGORITHMS and len(cells) == 8:
            rows[m.group(1)] = cells
    assert set(rows) == set(ALGORITHMS)
    guarantee = {"optimal": "optimal", "weighted": "weighted", "fewest_steps": "fewest steps", "none": "none"}
    for name, cells in rows.items():
        spec = ALGORITHMS[name]
        assert cells[2] == ", ".join(str(n) for n in spec.neighborhoods), name
        assert cells[3] == ", ".join(spec.corner_rules), name
        assert cells[4] == ("yes" if spec.cell_costs else "no"), name
        assert cells[5] == spec.path_kind and cells[6] == guarantee[spec.optimality], name


@pytest.mark.parametrize("page", ["README.md", "docs/contract.md"])
def test_examples_in_the_docs_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the examples read the maps shipped with gridnav, from any folder
    path = ROOT / page
    if not path.exists():
        pytest.fail(f"{page} is missing")
    result = doctest.testfile(str(path), module_relative=False, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0


def console_examples(page):
    """``$ gridnav ...`` lines of a page's console blocks, with the exit code they document."""
    for line in (ROOT / page).read_text().splitlines():
        if line.startswith("$ gridnav "):
            command, _, comment = line[2:].partition("#")
            m = re.search(r"exits (\d+)", comment)
            yield command.split(), int(m.group(1)) if m else 0


DOC_PAGES = ["README.md", "docs/cli.md", "docs/robot-maps.md"]


@pytest.mark.parametrize("page", DOC_PAGES)
def test_console_examples_run_with_their_documented_exit_code(page, tmp_path, monkeypatch, capsys):
    """Every ``$ gridnav ...`` line, run as written (through the entry point) from an empty temporary folder."""
    from conftest import run_cli

    examples = list(console_examples(page))
    assert examples, f"{page} shows no console example"
    monkeypatch.chdir(tmp_path)
    for command, code in examples:
        assert not any("shared/data" in a for a in command), f"{page}: {command} needs data a user does not have"
        status, _, err = run_cli(command[1:], capsys)
        assert status == code, (command, err)
        assert "Traceback" not in err


def python_blocks(page):
    """The ```python blocks of a page that are scripts (not doctests)."""
    text = (ROOT / page).read_text()
    return [block for block in re.findall(r"```python\n(.*?)```", text, re.S) if not block.lstrip().startswith(">>>")]


@pytest.mark.parametrize("page", DOC_PAGES)
def test_python_examples_run_from_any_folder(page, tmp_path, monkeypatch):
    import contextlib
    import io

    monkeypatch.chdir(tmp_path)
    for code in python_blocks(page):
        with contextlib.redirect_stdout(io.StringIO()):
            exec(compile(code, page, "exec"), {})
