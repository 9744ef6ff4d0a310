"""The explorer in a real browser: headless Chromium (Debian's) driven by Playwright.

Each test starts ``flexdyn explore MODEL --no-browser --port 0``, loads the page and
reads what a person would read; the references are the command line's answers for
the same model file (``flexdyn frequencies/eigenvalues ... --json``), run in another
process.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import yaml
from playwright.sync_api import expect

from flexdyn.io.yamlio import load_yaml

from .conftest import ROOT, cli_json

ARM = "examples/book_arm.yaml"
CONTROLLED = "examples/book_arm_controlled.yaml"
TIMEOUT = 60_000   # ms; a first computation includes starting the job server


def _open(page, server):
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.goto(server.url)
    return errors


def _table(page, selector):
    rows = page.locator(f"{selector} tbody tr")
    return [[c.strip() for c in rows.nth(i).locator("td").all_inner_texts()]
            for i in range(rows.count())]


def _significant_digits(text):
    mantissa = re.sub(r"[eE].*$", "", text).replace("-", "").replace(".", "").lstrip("0")
    return len(mantissa)


def _assert_frequencies_match(rows, ref):
    """Hz and rad/s columns agree with the CLI's JSON to 7 significant digits."""
    assert len(rows) == len(ref["omega"])
    for row, w, f in zip(rows, ref["omega"], ref["hz"]):
        hz, omega = row[1], row[2]
        assert _significant_digits(hz) >= 7 and _significant_digits(omega) >= 7
        assert float(hz) == pytest.approx(f, rel=5e-8)
        assert float(omega) == pytest.approx(w, rel=5e-8)


def _edited_copy(tmp_path, source, path, value):
    """The model file with one field changed, under the same relative name."""
    data = load_yaml(ROOT / source)
    node = data
    toks = re.findall(r"[A-Za-z_]\w*|\[\d+\]", path)
    for t in toks[:-1]:
        node = node[int(t[1:-1])] if t.startswith("[") else node[t]
    node[toks[-1]] = value
    out = tmp_path / source
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(yaml.safe_dump(data, sort_keys=False))
    return out


def test_frequencies_table_matches_the_command_line(page, start_server, shot):
    server = start_server(ARM)
    errors = _open(page, server)
    expect(page.locator("#frequencies tbody tr")).to_have_count(8, timeout=TIMEOUT)
    status, ref, _ = cli_json("frequencies", ARM, "--count", "8", "--json")
    assert status == 0
    _assert_frequencies_match(_table(page, "#frequencies"), ref)
    assert ref["certificate"]["method"] in page.inner_text("#certificate")
    # the other panels drew: mode animation, Bode, impulse response, commands
    expect(page.locator("#modes-plot .main-svg").first).to_be_visible(timeout=TIMEOUT)
    expect(page.locator("#bode-plot .main-svg").first).to_be_visible(timeout=TIMEOUT)
    expect(page.locator("#response-plot .main-svg").first).to_be_visible(timeout=TIMEOUT)
    expect(page.locator("#status")).to_have_text("up to date", timeout=TIMEOUT)
    assert "flexdyn frequencies book_arm.yaml --count 8 --json" in page.inner_text("#commands")
    shot(page, "explore-book-arm")
    assert errors == []


def test_moving_a_slider_changes_the_frequencies(page, start_server, tmp_path, shot):
    server = start_server(ARM)
    _open(page, server)
    expect(page.locator("#frequencies tbody tr")).to_have_count(8, timeout=TIMEOUT)
    first = page.locator("#frequencies tbody tr").first.locator("td").nth(1)
    before = first.inner_text()
    slider = page.locator('input[type=range][data-path="elements[0].k_rot"]')
    box = slider.bounding_box()
    page.mouse.move(box["x"] + box["width"] * 0.25, box["y"] + box["height"] / 2)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] * 0.9, box["y"] + box["height"] / 2, steps=8)
    page.mouse.up()
    expect(first).not_to_have_text(before, timeout=TIMEOUT)
    expect(page.locator("#status")).to_have_text("up to date", timeout=TIMEOUT)
    value = page.locator('input.value[data-path="elements[0].k_rot"]').input_value()
    assert float(value) > 6.28e4                  # dragged to the right: a stiffer joint
    edited = _edited_copy(tmp_path, ARM, "elements[0].k_rot", float(value))
    status, ref, _ = cli_json("frequencies", edited, "--count", "8", "--json")
    _assert_frequencies_match(_table(page, "#frequencies"), ref)
    assert float(first.inner_text()) > float(before)
    shot(page, "explore-slider")


def test_a_box_on_the_s_plane_finds_the_roots_in_it(page, start_server, shot):
    server = start_server(CONTROLLED)
    _open(page, server)
    # damped: the table shows the certified eigenvalues in the model's region
    expect(page.locator("#frequencies tbody tr")).to_have_count(4, timeout=TIMEOUT)
    expect(page.locator("#status")).to_have_text("up to date", timeout=TIMEOUT)
    area = page.locator("#splane-plot .nsewdrag").first.bounding_box()
    x0, y0 = area["x"] + 0.35 * area["width"], area["y"] + 0.15 * area["height"]
    page.mouse.move(x0, y0)
    page.mouse.down()
    page.mouse.move(x0 + 0.6 * area["width"], y0 + 0.8 * area["height"], steps=12)
    page.mouse.up()
    winding = page.locator("#winding")
    expect(winding).to_have_attribute("data-region", re.compile(r"^\["), timeout=TIMEOUT)
    region = [float(v) for v in winding.get_attribute("data-region").strip("[]").split(",")]
    spec = ":".join(repr(v) for v in region)
    status, ref, _ = cli_json("eigenvalues", CONTROLLED, f"--region={spec}", "--json")
    assert status == 0
    rows = _table(page, "#roots")
    assert int(winding.get_attribute("data-winding")) == ref["winding_number"] == len(rows)
    assert len(rows) >= 1                          # the box holds at least one eigenvalue
    for row, (re_, im) in zip(rows, ref["eigenvalues"]):
        scale = abs(complex(re_, im))
        assert abs(float(row[0]) - re_) <= 5e-8 * scale
        assert abs(float(row[1]) - im) <= 5e-8 * scale
    assert f"--region {':'.join(f'{v:.8g}' for v in region)}" in page.inner_text("#commands")

    # a short sweep traces its locus, with progress
    page.select_option("#sweep-path", "elements[0].controller.rigid_pd.damping_ratio")
    page.fill("#sweep-start", "0.8")
    page.fill("#sweep-stop", "1.2")
    page.fill("#sweep-n", "3")
    page.fill("#region", "-150:10:-1:150")
    page.click("#sweep-run")
    expect(page.locator("#sweep-status")).to_have_text("done", timeout=TIMEOUT)
    assert page.locator("#sweep-progress").evaluate("e => e.value") == 1
    assert page.locator("#sweep-plot .scatterlayer .trace").count() >= 2
    shot(page, "explore-s-plane")


def test_a_malformed_value_gets_the_fields_message_and_keeps_the_results(
        page, start_server, tmp_path):
    server = start_server(ARM)
    _open(page, server)
    expect(page.locator("#frequencies tbody tr")).to_have_count(8, timeout=TIMEOUT)
    expect(page.locator("#status")).to_have_text("up to date", timeout=TIMEOUT)
    before = page.inner_text("#frequencies")
    field = page.locator('input.value[data-path="elements[1].length"]')
    msg = page.locator('.field-msg[data-path="elements[1].length"]')
    for text in ("-0.35", "long"):
        field.fill(text)
        field.press("Enter")
        expect(msg).to_contain_text(repr(yaml.safe_load(text)), timeout=TIMEOUT)
        # the command line's message for a model file holding the same value
        bad = _edited_copy(tmp_path, ARM, "elements[1].length", yaml.safe_load(text))
        status, _, err = cli_json("frequencies", ARM, "--count", "8", cwd=tmp_path)
        assert bad.exists() and status == 2
        assert err.strip() == f"flexdyn frequencies: error: {msg.inner_text()}"
        assert "invalid" in field.get_attribute("class")
        page.wait_for_timeout(300)
        assert page.inner_text("#frequencies") == before
        assert page.inner_text("#status") == "up to date"
    field.fill("0.35")                 # a good value clears the message
    field.press("Enter")
    expect(msg).to_be_empty(timeout=TIMEOUT)
    assert "invalid" not in field.get_attribute("class")


def test_save_the_model_and_load_it_back(page, start_server, tmp_path):
    server = start_server(ARM)
    _open(page, server)
    expect(page.locator("#frequencies tbody tr")).to_have_count(8, timeout=TIMEOUT)
    first = page.locator("#frequencies tbody tr").first.locator("td").nth(1)
    before = first.inner_text()
    mass = page.locator('input.value[data-path="elements[8].mass"]')
    mass.fill("7.5")
    mass.press("Enter")
    expect(first).not_to_have_text(before, timeout=TIMEOUT)
    with page.expect_download() as info:
        page.click("#save")
    saved = tmp_path / info.value.suggested_filename
    info.value.save_as(saved)
    assert saved.name == "book_arm-explored.yaml"
    data = load_yaml(saved)
    assert data["elements"][8]["mass"] == 7.5
    expected = load_yaml(ROOT / ARM)
    expected["elements"][8]["mass"] = 7.5
    assert data == expected
    status, ref, _ = cli_json("frequencies", saved, "--count", "8", "--json")
    assert status == 0
    _assert_frequencies_match(_table(page, "#frequencies"), ref)

    # back to the original mass, then load the saved file back into the page
    mass.fill("10")
    mass.press("Enter")
    expect(first).to_have_text(before, timeout=TIMEOUT)
    page.set_input_files("#open-file", str(saved))
    expect(page.locator("#model-source")).to_have_text("book_arm-explored.yaml",
                                                       timeout=TIMEOUT)
    expect(page.locator('input.value[data-path="elements[8].mass"]')).to_have_value("7.5")
    expect(first).not_to_have_text(before, timeout=TIMEOUT)
    expect(page.locator("#status")).to_have_text("up to date", timeout=TIMEOUT)
    _assert_frequencies_match(_table(page, "#frequencies"), ref)
    np.testing.assert_allclose(float(first.inner_text()), ref["hz"][0], rtol=5e-8)
