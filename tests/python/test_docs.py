# SPDX-License-Identifier: BSD-3-Clause
"""The README's parameter table is the one the C++ field table makes (no default written twice)."""

import re
from pathlib import Path

from layerscan.cli import parameter_table

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_parameter_table_matches_the_config():
    text = README.read_text()
    block = re.search(r"<!-- params:begin -->\n(.*?)\n<!-- params:end -->", text, re.S)
    assert block, "README.md lost its parameter table markers"
    assert block.group(1) == parameter_table(), "regenerate it with: layerscan params"


def test_readme_names_the_two_setup_commands():
    text = README.read_text()
    assert "make demo" in text and "make test" in text
