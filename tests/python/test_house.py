# SPDX-License-Identifier: BSD-3-Clause
"""The house rules: the docs link only to what is in the repository, nothing outside tests/
points into ../shared, no C++ function in cpp/src is longer than 80 lines."""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def tracked(*patterns):
    out = subprocess.run(["git", "ls-files", *patterns], cwd=ROOT, capture_output=True, text=True)
    if out.returncode != 0:
        pytest.skip("not a git checkout")
    return [ROOT / p for p in out.stdout.split()]


def test_docs_link_only_to_files_in_the_repository():
    for md in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", md.read_text()):
            if re.match(r"[a-z]+://", target):
                continue
            assert (md.parent / target).exists(), f"{md.name}: dead link {target}"


def test_nothing_outside_the_tests_points_into_shared():
    for path in tracked():
        rel = path.relative_to(ROOT).as_posix()
        if rel.startswith(("tests/", ".ci/")) or rel == "Makefile" or not path.is_file():
            continue
        try:
            text = path.read_text()
        except UnicodeDecodeError:
            continue
        assert "../shared" not in text and "_NOTES" not in text, rel


def function_lengths(text: str):
    """(first line, lines) of each function body at namespace level: a '{' that ends a
    signature ('...)' plus qualifiers) outside any other function, counted to its '}'."""
    stack, out = [], []
    lines = text.split("\n")
    for n, line in enumerate(lines):
        code = re.sub(r'"(\\.|[^"\\])*"', '""', re.sub(r"//.*", "", line))
        head = code.split("{")[0].strip() or (lines[n - 1].strip() if n else "")
        for ch in code:
            if ch == "{":
                is_fn = (
                    ("f", n)
                    if not any(k == "f" for k, _ in stack)
                    and re.search(
                        r"\)\s*(const)?\s*(noexcept)?\s*(override)?\s*(->\s*[\w:<>]+)?\s*$", head
                    )
                    and not re.search(
                        r"\b(namespace|struct|class|enum|if|for|while|switch|catch)\b", head
                    )
                    else ("o", n)
                )
                stack.append(is_fn)
            elif ch == "}" and stack:
                kind, start = stack.pop()
                if kind == "f":
                    out.append((start + 1, n - start + 1))
    return out


def test_function_lengths_counts_a_known_body():
    text = "namespace a {\nint f(int x) {\n  if (x) {\n    return 1;\n  }\n  return 0;\n}\n}\n"
    assert function_lengths(text) == [(2, 6)]


def test_no_cpp_function_in_src_is_longer_than_80_lines():
    long = [
        f"{p.relative_to(ROOT)}:{start} ({n} lines)"
        for p in sorted((ROOT / "cpp" / "src").rglob("*.cpp"))
        for start, n in function_lengths(p.read_text())
        if n > 80
    ]
    assert not long, "split these by step: " + ", ".join(long)
