"""``<include path=...>``: trees split over files, as BT.CPP v4 loads them."""

from __future__ import annotations

from pathlib import Path

import pytest

from vinenav.bt import BtContext, TreeError, load_tree
from vinenav.core.clock import Clock

from .helpers import S, registry

MAIN = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <include path="parts/child.xml"/>
  <BehaviorTree ID="Main">
    <Sequence name="top">
      <Flag name="a"/>
      <SubTree ID="Child" name="child"/>
    </Sequence>
  </BehaviorTree>
</root>
"""

CHILD = """\
<root BTCPP_format="4" main_tree_to_execute="Child">
  <include path="leaf.xml"/>
  <BehaviorTree ID="Child">
    <SubTree ID="Leaf" name="deeper"/>
  </BehaviorTree>
</root>
"""

LEAF = """\
<root BTCPP_format="4">
  <BehaviorTree ID="Leaf">
    <Scripted script="S" name="inner"/>
  </BehaviorTree>
</root>
"""


def _write(tmp_path: Path, main: str = MAIN, child: str = CHILD, leaf: str = LEAF) -> Path:
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "child.xml").write_text(child)
    (tmp_path / "parts" / "leaf.xml").write_text(leaf)
    (tmp_path / "main.xml").write_text(main)
    return tmp_path / "main.xml"


def _error(source: str | Path) -> TreeError:
    with pytest.raises(TreeError) as info:
        load_tree(source, registry())
    assert "\n" not in str(info.value)
    return info.value


def test_included_trees_load_relative_to_the_including_file(tmp_path: Path) -> None:
    main = _write(tmp_path)
    tree = load_tree(main, registry())  # its main tree, not the included files' ones
    tree.setup(BtContext(clock=Clock()))
    assert tree.name == "Main"
    assert tree.tick() is S
    assert set(tree.tree_ids) == {"Main", "Child", "Leaf"}
    files = {n.node_path: Path(n.source_file).name for n in tree.nodes}
    assert files["Main/top/a"] == "main.xml"
    assert files["Main/top/child/deeper"] == "child.xml"
    assert files["Main/top/child/deeper/inner"] == "leaf.xml"


def test_xml_text_includes_from_the_working_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _write(tmp_path)
    monkeypatch.chdir(tmp_path)
    tree = load_tree(MAIN, registry())
    assert tree.name == "Main"


def test_an_error_in_an_included_file_names_that_file_and_line(tmp_path: Path) -> None:
    main = _write(tmp_path, leaf=LEAF.replace("Scripted", "Scriptd"))
    err = _error(main)
    assert err.file is not None
    assert Path(err.file).name == "leaf.xml"
    assert err.line == 3
    assert "unknown node ID 'Scriptd'" in str(err)


def test_missing_file_cycle_and_duplicate_ids_are_one_line_errors(tmp_path: Path) -> None:
    missing = _error(_write(tmp_path, child=CHILD.replace("leaf.xml", "nope.xml")))
    assert "include path='nope.xml'" in str(missing)
    assert "cannot read" in str(missing)
    assert missing.file is not None
    assert Path(missing.file).name == "child.xml"

    cycle_dir = tmp_path / "cycle"
    cycle_dir.mkdir()
    looped = _error(
        _write(
            cycle_dir,
            leaf=LEAF.replace(
                '<root BTCPP_format="4">', '<root BTCPP_format="4"><include path="child.xml"/>'
            ),
        )
    )
    assert "include cycle" in str(looped)

    dup_dir = tmp_path / "dup"
    dup_dir.mkdir()
    twice = _error(_write(dup_dir, leaf=LEAF.replace('ID="Leaf"', 'ID="Main"')))
    assert "'Main' defined twice" in str(twice)
    assert "leaf.xml" in str(twice)


def test_ros_package_includes_are_refused(tmp_path: Path) -> None:
    xml = '<root><include ros_pkg="nav2_bt_navigator" path="x.xml"/></root>'
    assert "ros_pkg" in str(_error(xml))
