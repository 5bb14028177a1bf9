"""``vinenav tree show|validate|models``: what users see; exit 2 with one line on bad trees."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from vinenav.cli.main import main
from vinenav.mission.nodes import mission_registry, packaged_trees

GOOD = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <RecoveryNode name="nav" number_of_retries="2">
      <Sequence>
        <AlwaysSuccess name="plan"/>
        <Delay delay_msec="500"><AlwaysSuccess name="follow"/></Delay>
      </Sequence>
      <SubTree ID="Recover" _autoremap="true"/>
    </RecoveryNode>
  </BehaviorTree>
  <BehaviorTree ID="Recover">
    <RoundRobin><AlwaysFailure name="spin"/><AlwaysSuccess name="wait"/></RoundRobin>
  </BehaviorTree>
</root>
"""


@pytest.fixture
def good(tmp_path: Path) -> Path:
    path = tmp_path / "good.xml"
    path.write_text(GOOD)
    return path


def test_validate_ok(good: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", "validate", str(good)]) == 0
    assert capsys.readouterr().out == "ok\n"


def test_validate_reports_one_line_with_file_and_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text(GOOD.replace('<AlwaysFailure name="spin"/>', '<Spinn name="spin"/>'))
    assert main(["tree", "validate", str(bad)]) == 2
    out = capsys.readouterr().out
    assert out.count("\n") == 1
    assert out.startswith(f"{bad}:12: Main/nav/Recover/RoundRobin/spin: unknown node ID 'Spinn'")


def test_validate_missing_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", "validate", str(tmp_path / "none.xml")]) == 2
    assert "no packaged tree named" in capsys.readouterr().out


def test_show_draws_the_tree(good: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["tree", "show", str(good)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("Main")
    assert lines[1] == '└── RecoveryNode "nav"  [number_of_retries=2]'
    assert "    ├── Sequence" in lines
    assert any(line.endswith("Delay  [delay_msec=500]") for line in lines)
    assert "    └── SubTree Recover" in lines
    assert lines[-1] == '            └── AlwaysSuccess "wait"'


def test_show_bad_tree_is_one_line_on_stderr(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text(GOOD.replace("<Sequence>", '<Sequence rate="3">'))
    assert main(["tree", "show", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert f"{bad}:4: Main/nav/Sequence: attribute 'rate' is not a port of Sequence" in err


def test_models_is_a_groot2_tree_nodes_model_of_every_node(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["tree", "models"]) == 0
    root = ET.fromstring(capsys.readouterr().out)
    assert root.tag == "root"
    assert root.get("BTCPP_format") == "4"
    (model,) = root.findall("TreeNodesModel")
    kinds = {element.get("ID"): element.tag for element in model}
    assert set(kinds) == set(mission_registry().ids())
    assert kinds["RecoveryNode"] == "Control"
    assert kinds["Inverter"] == "Decorator"
    assert kinds["AlwaysSuccess"] == "Action"
    rate = model.find("Decorator[@ID='RateController']/input_port")
    assert rate is not None
    assert (rate.get("name"), rate.get("type"), rate.get("default")) == ("hz", "double", "10.0")


@pytest.mark.parametrize("name", ["main_gnss", "main_lidar"])
def test_packaged_main_trees_validate(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    if name not in packaged_trees():
        pytest.skip(f"{name} is not packaged in this checkout")
    assert main(["tree", "validate", name]) == 0
    assert capsys.readouterr().out == "ok\n"
