"""Loading and validation: every malformed tree is a one-line TreeError with the right line."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from vinenav.bt import Blackboard, BtContext, TreeError, load_tree
from vinenav.core.clock import Clock

from .helpers import S, leaf, registry

GOOD = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence name="top">
      <Flag name="a"/>
      <SubTree ID="Child" name="child" x="{outer}"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Child">
    <Scripted script="S" name="inner"/>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Flag"/>
  </TreeNodesModel>
</root>
"""


def _error(xml: str) -> TreeError:
    with pytest.raises(TreeError) as info:
        load_tree(xml, registry())
    message = str(info.value)
    assert "\n" not in message
    return info.value


def test_good_tree_loads_from_string_path_and_path_string(tmp_path: Path) -> None:
    file = tmp_path / "good.xml"
    file.write_text(GOOD)
    for source in (GOOD, file, str(file)):
        tree = load_tree(source, registry())
        tree.setup(BtContext(clock=Clock()))
        assert tree.tick() is S
        assert tree.name == "Main"
    assert [n.node_path for n in tree.nodes] == [
        "Main/top",
        "Main/top/a",
        "Main/top/child",
        "Main/top/child/inner",
    ]


def test_groot2_metadata_attributes_are_ignored() -> None:
    xml = GOOD.replace('<Flag name="a"/>', '<Flag name="a" _uid="7"/>').replace(
        'name="child" x="{outer}"', 'name="child" x="{outer}" _fullpath="top/child"'
    )
    tree = load_tree(xml, registry())
    assert len(tree.nodes) == 4


def test_unnamed_nodes_take_their_id_and_duplicates_are_numbered() -> None:
    xml = (
        '<root BTCPP_format="4"><BehaviorTree ID="M">'
        "<Sequence><Flag/><Flag/></Sequence></BehaviorTree></root>"
    )
    tree = load_tree(xml, registry())
    assert [n.node_path for n in tree.nodes] == [
        "M/Sequence",
        "M/Sequence/Flag",
        "M/Sequence/Flag#2",
    ]


def test_explicit_action_tag_and_main_tree_override() -> None:
    xml = GOOD.replace('<Flag name="a"/>', '<Action ID="Flag" name="a"/>')
    tree = load_tree(xml, registry(), main_tree="Child")
    assert tree.root.name == "inner"
    tree = load_tree(xml, registry())
    assert isinstance(leaf(tree, "a"), object)


@pytest.mark.parametrize(
    ("old", "new", "line", "pattern"),
    [
        (
            '<Flag name="a"/>',
            '<Flagg name="a"/>',
            4,
            r"Main/top/a: unknown node ID 'Flagg' \(did you mean 'Flag'\?\)",
        ),
        (
            '<Scripted script="S" name="inner"/>',
            '<Delay name="inner"><Flag/></Delay>',
            9,
            "missing required input port 'delay_msec'",
        ),
        (
            '<Flag name="a"/>',
            '<Flag name="a" speed="3"/>',
            4,
            "attribute 'speed' is not a port of Flag",
        ),
        (
            '<Flag name="a"/>',
            '<Delay delay_msec="soon"><Flag/></Delay>',
            4,
            r"port 'delay_msec': 'soon' is not an integer",
        ),
        (
            '<Flag name="a"/>',
            '<RateController hz="0"><Flag/></RateController>',
            4,
            "hz must be > 0",
        ),
        (
            '<Flag name="a"/>',
            "<Inverter><Flag/><Flag/></Inverter>",
            4,
            "Inverter needs exactly 1 child, has 2",
        ),
        ('<Flag name="a"/>', "<Inverter/>", 4, "Inverter needs exactly 1 child, has 0"),
        (
            '<Flag name="a"/>',
            '<Flag name="a"><Flag/></Flag>',
            4,
            r"Flag needs no children \(it is a leaf\), has 1",
        ),
        ('<Flag name="a"/>', "<Sequence/>", 4, "Sequence needs at least 1 child, has 0"),
        (
            '<Flag name="a"/>',
            "<RecoveryNode><Flag/></RecoveryNode>",
            4,
            "RecoveryNode needs exactly 2 children, has 1",
        ),
        (
            'ID="Child" name="child"',
            'ID="Kid" name="child"',
            5,
            r"Main/top/child: unknown SubTree ID 'Kid'",
        ),
        (
            '<Scripted script="S" name="inner"/>',
            '<SubTree ID="Main"/>',
            9,
            r"SubTree recursion: Main -> Child -> Main",
        ),
        ('<Flag name="a"/>', '<Flag name="a">', 6, "malformed XML: mismatched tag"),
        (
            'main_tree_to_execute="Main"',
            'main_tree_to_execute="Nope"',
            1,
            "main tree 'Nope' is not defined",
        ),
        ('BTCPP_format="4"', 'BTCPP_format="3"', 1, "BTCPP_format='3' is not supported"),
        ('<Flag name="a"/>', '<Timeout msec="-5"><Flag/></Timeout>', 4, "msec must be >= 0"),
        ('<Flag name="a"/>', '<Repeat num_cycles="2.5"><Flag/></Repeat>', 4, "is not an integer"),
        (
            '<Flag name="a"/>',
            '<Parallel success_count="3"><Flag/></Parallel>',
            4,
            "exceeds the 1 children",
        ),
        (
            '<Flag name="a"/>',
            '<SetBlackboard value="1" output_key="k" extra="2"/>',
            4,
            "attribute 'extra'",
        ),
        (
            'name="child" x="{outer}"',
            'name="child" _autoremap="maybe"',
            5,
            "_autoremap: 'maybe' is not a bool",
        ),
        ('<Flag name="a"/>', '<Flag name="a" _skipIf="x"/>', 4, "script attribute '_skipIf'"),
        ('name="child" x="{outer}"', 'name="child" _while="1"', 5, "script attribute '_while'"),
    ],
)
def test_validation_errors_carry_file_line_and_path(
    old: str, new: str, line: int, pattern: str
) -> None:
    assert old in GOOD
    err = _error(GOOD.replace(old, new))
    assert err.line == line
    assert err.file == "<string>"
    assert str(err).startswith(f"<string>:{line}: ")
    assert re.search(pattern, str(err)), str(err)


def test_error_names_the_file(tmp_path: Path) -> None:
    file = tmp_path / "bad.xml"
    file.write_text(GOOD.replace('<Flag name="a"/>', '<Nope name="a"/>'))
    with pytest.raises(TreeError, match=rf"^{file}:4: Main/top/a: unknown node ID 'Nope'"):
        load_tree(file, registry())


def test_unreadable_file_is_a_tree_error(tmp_path: Path) -> None:
    with pytest.raises(TreeError, match="cannot read tree file"):
        load_tree(tmp_path / "missing.xml", registry())


@pytest.mark.parametrize(
    ("xml", "pattern"),
    [
        ("<root/>", "no <BehaviorTree>"),
        ("<tree/>", "document element must be <root>"),
        (
            '<root><BehaviorTree ID="A"><Flag/></BehaviorTree>'
            '<BehaviorTree ID="B"><Flag/></BehaviorTree></root>',
            "no main_tree_to_execute",
        ),
        (
            '<root><BehaviorTree ID="A"><Flag/></BehaviorTree>'
            '<BehaviorTree ID="A"><Flag/></BehaviorTree></root>',
            "defined twice",
        ),
        (
            '<root><BehaviorTree ID="A"><Flag/><Flag/></BehaviorTree></root>',
            "exactly 1 root node, has 2",
        ),
        ('<root><include path="/nonexistent/x.xml"/></root>', "include path=.*cannot read"),
        ('<root><Include path="x.xml"/></root>', "unexpected <Include>"),
        ('<!DOCTYPE r [<!ENTITY e "x">]><root/>', "entity declarations are not allowed"),
        ("", "malformed XML"),
    ],
)
def test_document_structure_errors(xml: str, pattern: str) -> None:
    with pytest.raises(TreeError, match=pattern):
        load_tree(xml if xml else "<", registry())


SUBTREES = """\
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <SetBlackboard value="parent" output_key="shared"/>
      <SetBlackboard value="parent" output_key="local"/>
      <SubTree ID="Remapped" inner="{shared}" literal="42"/>
      <SubTree ID="Isolated"/>
      <SubTree ID="Auto" _autoremap="true"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Remapped">
    <Sequence>
      <SetBlackboard value="{literal}" output_key="copied"/>
      <SetBlackboard value="from-remapped" output_key="inner"/>
      <SetBlackboard value="remapped-local" output_key="local"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Isolated">
    <Sequence>
      <SetBlackboard value="isolated" output_key="local"/>
      <SetBlackboard value="isolated" output_key="shared"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Auto">
    <Sequence>
      <SetBlackboard value="{local}" output_key="seen_by_auto"/>
      <SetBlackboard value="auto-private" output_key="_private"/>
    </Sequence>
  </BehaviorTree>
</root>
"""


def test_subtree_remapping_isolates_blackboards_like_btcpp() -> None:
    board = Blackboard()
    tree = load_tree(SUBTREES, registry(), blackboard=board)
    tree.setup(BtContext(clock=Clock()))
    assert tree.tick() is S
    # Remapped port writes through to the parent key; unremapped keys stay inside.
    assert board.get("shared") == "from-remapped"
    assert board.get("local") == "parent"
    # A subtree without remapping sees and changes nothing of its parent.
    # _autoremap shares every key (read and write) except private "_" keys.
    assert board.get("seen_by_auto") == "parent"
    assert not board.has("_private")
    assert not board.has("copied")
    assert not board.has("literal")
    assert sorted(board.keys()) == ["local", "seen_by_auto", "shared"]
    remapped = tree.find("Main/Sequence/Remapped/Sequence/SetBlackboard").blackboard
    assert remapped.get("copied") == "42"
    assert remapped.get("local") == "remapped-local"


def test_blackboard_scopes_and_root_keys() -> None:
    root = Blackboard({"a": 1})
    child = root.scope({"x": "a"})
    grandchild = child.scope(autoremap=True)
    grandchild.set("x", 5)  # autoremap -> child's x -> root's a
    assert root.get("a") == 5
    grandchild.set("@top", "r")
    assert root.get("top") == "r"
    assert not child.has("a")
    child.set("own", 1)
    assert not root.has("own")
    assert grandchild.get("own") == 1


def test_absurd_depth_and_size_are_tree_errors() -> None:
    deep = "<Inverter>" * 300 + "<Flag/>" + "</Inverter>" * 300
    with pytest.raises(TreeError, match="nested deeper than 200 levels"):
        load_tree(
            f'<root BTCPP_format="4"><BehaviorTree ID="M">{deep}</BehaviorTree></root>', registry()
        )
    fan = "<Sequence>" + '<SubTree ID="B"/>' * 30 + "</Sequence>"
    trees = "".join(
        f'<BehaviorTree ID="{a}"><Sequence>'
        + f'<SubTree ID="{b}"/>' * 50
        + "</Sequence></BehaviorTree>"
        for a, b in (("B", "C"), ("C", "D"))
    )
    xml = (
        f'<root BTCPP_format="4" main_tree_to_execute="A"><BehaviorTree ID="A">{fan}</BehaviorTree>'
        f'{trees}<BehaviorTree ID="D"><Flag/></BehaviorTree></root>'
    )
    with pytest.raises(TreeError, match="more than 20000 nodes"):
        load_tree(xml, registry())
