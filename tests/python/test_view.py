"""sbmpc.view against `sbmpc view` (the same page, byte for byte) and the documents it draws."""
import json
import re

import pytest

import sbmpc
from conftest import DATA, LOOP_2D, TABLE_4_3

SEC_4_2_4 = DATA / "scenarios" / "sec-4.2.4"
SCENE = re.compile(r'<script type="application/json" id="sbmpc-scene">(.*?)</script>', re.S)


def scene_of(html):
    """The scene document the page embeds (what it draws)."""
    m = SCENE.search(html)
    assert m, "no scene document in the page"
    return json.loads(m.group(1))


def test_view_equals_the_cli_page(cli, tmp_path):
    scenario = SEC_4_2_4 / "000.json"
    result = tmp_path / "plan.json"
    cli("plan", scenario, "-o", result)
    page = tmp_path / "cli.html"
    cli("view", scenario, result, "-o", page)
    # A path overlay is labelled with the path, as on the command line: the same bytes.
    out = tmp_path / "py.html"
    v = sbmpc.view(scenario, str(result), out=out)
    assert v.path == str(out)
    assert out.read_bytes() == page.read_bytes()
    assert v.html == page.read_text()
    # A Result object read from that file, with the same label: the same page again.
    r = sbmpc.load_result(str(result))
    assert sbmpc.view(scenario, r, labels=[str(result)]).html == v.html


def test_view_draws_the_plan_and_the_run(tmp_path):
    r = sbmpc.plan(SEC_4_2_4 / "001.json")
    assert r.status == "success"
    scene = scene_of(sbmpc.view(SEC_4_2_4 / "001.json", r, labels=["plan"]).html)
    (o,) = scene["overlays"]
    assert o["label"] == "plan" and o["status"] == "success" and o["cost"] == r.cost
    doc = json.loads(open(SEC_4_2_4 / "001.json").read())
    assert len(scene["obstacles"]) == len(doc["obstacles"])

    loop = sorted(LOOP_2D.glob("*.json"))[0]
    run = sbmpc.run(loop)
    page = sbmpc.view(loop, run).html
    (o,) = scene_of(page)["overlays"]
    assert len(o["replans"]) == len(run.to_dict()["replans"])
    assert o["label"] == f"{run.status} 1"


def test_view_rejects_an_overlay_of_another_model(tmp_path):
    r = sbmpc.plan(TABLE_4_3 / "000.json")  # kinematic2d
    out = tmp_path / "v.html"
    with pytest.raises(sbmpc.ScenarioError, match=r"^x: model: "):
        sbmpc.view(SEC_4_2_4 / "000.json", r, labels=["x"], out=out)
    assert not out.exists()
    with pytest.raises(ValueError, match="labels"):
        sbmpc.view(TABLE_4_3 / "000.json", r, labels=[])
    with pytest.raises(TypeError, match=r"overlays\[0\]"):
        sbmpc.view(TABLE_4_3 / "000.json", 42)
    with pytest.raises(sbmpc.ScenarioError, match="cannot open"):
        sbmpc.view(TABLE_4_3 / "000.json", str(tmp_path / "missing.json"))


def test_view_displays_inline_in_jupyter():
    v = sbmpc.view(TABLE_4_3 / "000.json")
    h = v._repr_html_()
    assert h.startswith("<iframe") and "srcdoc=" in h
    assert "<script" not in h and "&lt;script" in h  # the page, escaped into the attribute
    assert "bytes" in repr(v)
