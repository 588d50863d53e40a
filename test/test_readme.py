"""The README's parameter tables are the schemas' (generated), and its commands exist."""
import re
from pathlib import Path

from auv_fsmc.recording.recorder_params import all_tables as markdown_tables

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def test_parameter_tables_match_the_schemas():
    block = re.search(r"<!-- params:begin.*?-->\n(.*?)\n<!-- params:end -->", README, re.S).group(1)
    assert block.strip() == markdown_tables().strip(), "regenerate with: python -m auv_fsmc.recording.recorder_params"


def test_the_two_setup_commands_come_first():
    setup = README.split("## Set-up", 1)[1].split("##", 1)[0]
    assert "make run" in setup and "make test" in setup
