"""The explorer's server through its HTTP and websocket API (a real ``flexdyn explore``
process): results against the command line, edits, errors, jobs, safety, Ctrl-C."""

from __future__ import annotations

import json
import urllib.error
import urllib.request

import numpy as np
import pytest
import yaml

from flexdyn.explore.server import bind, is_loopback
from flexdyn.io.yamlio import load_yaml

from .conftest import ROOT, cli_json

ARM = "examples/book_arm.yaml"
CONTROLLED = "examples/book_arm_controlled.yaml"


def _get(url, headers=None):
    req = urllib.request.Request(url, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, r.read(), dict(r.headers)
    except urllib.error.HTTPError as e:
        return e.code, e.read(), dict(e.headers)


def _post(url, body: bytes):
    req = urllib.request.Request(url, data=body, method="POST",
                                 headers={"Content-Type": "application/x-yaml"})
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


@pytest.mark.parametrize("host,loop", [("127.0.0.1", True), ("127.3.0.1", True),
                                       ("localhost", True), ("::1", True), ("[::1]", True),
                                       ("0.0.0.0", False), ("192.168.1.4", False),
                                       ("example.org", False)])
def test_is_loopback(host, loop):
    assert is_loopback(host) is loop


def test_bind_defaults_to_loopback():
    sock, bound = bind(None, 0)
    try:
        assert bound == "127.0.0.1" and sock.getsockname()[0] == "127.0.0.1"
    finally:
        sock.close()


def test_server_listens_on_loopback_whatever_the_environment(start_server, connect):
    """Without --host nothing (no environment variable) moves the server off 127.0.0.1."""
    s = start_server(ARM, env={"UVICORN_HOST": "0.0.0.0", "HOST": "0.0.0.0"})
    assert s.host == "127.0.0.1"
    assert "warning" not in "".join(s.stderr_lines)
    status, body, headers = _get(s.url)
    assert status == 200 and b'id="frequencies"' in body
    assert "script-src 'self'" in headers["content-security-policy"]
    # plotly.js comes from the installed plotly package, and the page loads nothing else
    status, js, _ = _get(s.url + "static/plotly.min.js")
    assert status == 200 and len(js) > 1_000_000
    assert b"cdn" not in body.lower() and b"https://" not in body


def test_non_loopback_host_only_with_host_flag_and_a_warning(start_server):
    s = start_server(ARM, "--host", "0.0.0.0")
    assert s.host == "127.0.0.1"     # the page's address on this machine
    rc, out, err = s.stop()
    assert rc == 0
    assert "flexdyn explore: warning: listening on 0.0.0.0, not on a loopback address" in err


def test_frequencies_and_edits_against_the_command_line(start_server, connect, tmp_path):
    s = start_server(ARM)
    c = connect(s.ws_url)
    model = c.wait(lambda m: m["type"] == "model")
    assert model["source"] == ARM and not model["damped"]
    got = c.result("frequencies")
    first_omega = got["omega"]
    status, ref, _ = cli_json("frequencies", ARM, "--count", "8", "--json")
    assert status == 0
    np.testing.assert_allclose(got["omega"], ref["omega"], rtol=1e-15)
    np.testing.assert_allclose(got["hz"], ref["hz"], rtol=1e-15)
    assert got["certificate"] == ref["certificate"]["method"]
    modes = c.result("modes")
    assert [m["number"] for m in modes["modes"]] == [1, 2, 3, 4]
    np.testing.assert_allclose([m["omega"] for m in modes["modes"]], ref["omega"][:4],
                               rtol=1e-15)
    frf = c.result("frf")
    assert frf["label"] == "w[9] / V[9]" and frf["units"] == "m/N"

    # an edit: the new results are those of the edited model file
    c.mark()
    c.send(op="edit", path="elements[0].k_rot", value="3.0e4")
    c.wait(lambda m: m["type"] == "accepted")
    got = c.result("frequencies")
    data = load_yaml(ROOT / ARM)
    data["elements"][0]["k_rot"] = 3.0e4
    edited = tmp_path / "edited.yaml"
    edited.write_text(yaml.safe_dump(data))
    status, ref, _ = cli_json("frequencies", edited, "--count", "8", "--json")
    np.testing.assert_allclose(got["omega"], ref["omega"], rtol=1e-15)
    assert got["omega"][0] < first_omega[0]      # a softer base joint: a lower first mode


def test_bad_edit_keeps_the_results(start_server, connect):
    s = start_server(ARM)
    c = connect(s.ws_url)
    first = c.result("frequencies")
    c.wait(lambda m: m["type"] == "done")
    c.send(op="edit", path="elements[1].length", value="-0.35")
    err = c.wait(lambda m: m["type"] == "input-error")
    assert err["path"] == "elements[1].length"
    assert err["message"] == ("examples/book_arm.yaml: elements[1] (timoshenko_beam): "
                              "field 'length': must be > 0.0 (got -0.35)")
    # nothing recomputed: a new page gets the old results
    c2 = connect(s.ws_url)
    m = c2.wait(lambda m: m["type"] == "model")
    assert {f["path"]: f["value"] for f in m["fields"]}["elements[1].length"] == 0.35
    assert c2.result("frequencies")["omega"] == first["omega"]
    c.send(op="explode")
    assert "op" in c.wait(lambda m: m["type"] == "bad-request")["message"]
    c.send(op="edit", path="elements[1].nonsense", value="1")
    assert "no editable field" in c.wait(lambda m: m["type"] == "input-error")["message"]


def test_search_matches_the_command_line_and_sweep_progress_cancel(start_server, connect):
    s = start_server(CONTROLLED)
    c = connect(s.ws_url)
    spectrum = c.result("spectrum")          # damped: the model's region, certified
    status, ref, _ = cli_json("eigenvalues", CONTROLLED, "--region", "-400:10:-1.3:3000",
                              "--json")
    assert status == 0
    np.testing.assert_allclose(np.array(spectrum["re"]) + 1j * np.array(spectrum["im"]),
                               [complex(*v) for v in ref["eigenvalues"]], rtol=1e-12)
    assert spectrum["winding_number"] == ref["winding_number"] == 4
    msg = c.wait(lambda m: m["type"] == "panel-error" and m["panel"] == "modes")
    c.mark()
    assert msg["message"].startswith("examples/book_arm_controlled.yaml: elements: the model "
                                     "is damped")
    region = [-150.0, -20.0, 50.0, 1000.0]
    c.send(op="search", region=region)
    got = c.result("eigen")
    status, ref, _ = cli_json("eigenvalues", CONTROLLED, "--region", "-150:-20:50:1000",
                              "--json")
    np.testing.assert_allclose(np.array(got["re"]) + 1j * np.array(got["im"]),
                               [complex(*v) for v in ref["eigenvalues"]], rtol=1e-12)
    assert got["winding_number"] == ref["winding_number"] == 2

    # a sweep reports progress and stops on cancel
    c.send(op="sweep", path="elements[0].controller.rigid_pd.damping_ratio", start=0.5,
           stop=1.5, n=40, region=[-150.0, 10.0, -1.0, 150.0])
    p = c.wait(lambda m: m["type"] == "progress")
    assert p["done"] == 1 and p["total"] == 40 and len(p["data"]["loci"]) >= 1
    c.send(op="cancel", job="sweep")
    c.wait(lambda m: m["type"] == "cancelled" and m["channel"] == "sweep")
    n = len(c.messages)
    with pytest.raises(AssertionError, match="no expected message"):
        c.wait(lambda m: m["type"] in ("progress", "result") and m.get("panel") == "sweep",
               timeout=2.0)
    assert all(m.get("panel") != "sweep" for m in c.messages[n:])


def test_an_edit_stops_a_stale_sweep(start_server, connect):
    s = start_server(CONTROLLED)
    c = connect(s.ws_url)
    c.result("spectrum")
    c.send(op="sweep", path="elements[2].mass", start=4.0, stop=12.0, n=40,
           region=[-150.0, 10.0, -1.0, 150.0])
    c.wait(lambda m: m["type"] == "progress")
    c.mark()
    c.send(op="edit", path="elements[2].mass", value="9")
    m = c.wait(lambda m: m["type"] == "cancelled" and m["channel"] == "sweep")
    assert m["reason"] == "the model changed"
    n = len(c.messages)
    c.result("spectrum")                     # the edited model's, after the sweep stopped
    assert all(m.get("panel") != "sweep" for m in c.messages[n:])


def test_save_upload_and_request_limits(start_server, connect, tmp_path):
    from flexdyn.explore.app import MAX_BODY_BYTES, MAX_MESSAGE_BYTES
    from flexdyn.model import load_model

    s = start_server(ARM)
    c = connect(s.ws_url)
    c.result("frequencies")
    c.send(op="edit", path="elements[2].mass", value="9.5")
    c.wait(lambda m: m["type"] == "accepted")
    status, body, headers = _get(s.url + "api/model.yaml")
    assert status == 200
    assert headers["content-disposition"] == 'attachment; filename="book_arm-explored.yaml"'
    saved = tmp_path / "saved.yaml"
    saved.write_bytes(body)
    assert load_model(saved).elements[2].mass == 9.5

    # upload: too large, not valid, valid
    import http.client

    conn = http.client.HTTPConnection(s.host, s.port, timeout=30)
    conn.putrequest("POST", "/api/model?name=big.yaml")
    conn.putheader("Content-Length", str(MAX_BODY_BYTES + 1))
    conn.endheaders()            # the body is refused before it is sent
    r = conn.getresponse()
    assert r.status == 413 and b"at most" in r.read()
    conn.close()
    status, out = _post(s.url + "api/model?name=bad.yaml",
                        body.replace(b"mass: 9.5", b"mass: -1"))
    assert status == 400
    assert out["error"] == "bad.yaml: elements[2] (mass): field 'mass': must be >= 0.0 (got -1)"
    c.mark()
    status, out = _post(s.url + "api/model?name=../../x%20y.yaml", body)
    assert status == 200 and out["ok"]
    m = c.wait(lambda m: m["type"] == "model")
    assert m["source"] == ".._.._x_y.yaml"   # a name only, never a path
    c.result("frequencies")

    # websocket messages are size-limited; a page from another origin cannot connect
    big = json.dumps({"op": "edit", "path": "elements[0].k_rot", "value": "1" * MAX_MESSAGE_BYTES})
    from websockets.exceptions import ConnectionClosed, InvalidStatus

    c.send_raw(big)
    with pytest.raises(ConnectionClosed) as closed:
        c.wait(lambda m: False, timeout=10.0)
    assert closed.value.rcvd.code == 1009          # "message too big"
    with pytest.raises(InvalidStatus) as refused:
        connect(s.ws_url, origin="http://evil.example")
    assert refused.value.response.status_code == 403
    connect(s.ws_url, origin=s.url.rstrip("/")).wait(lambda m: m["type"] == "model")
    # DNS rebinding: a Host that is not this machine's loopback name is refused
    status, _, _ = _get(s.url, headers={"Host": "evil.example"})
    assert status == 400


def test_ctrl_c_stops_cleanly(start_server, connect):
    s = start_server(CONTROLLED)
    c = connect(s.ws_url)
    c.wait(lambda m: m["type"] == "busy")   # a job is running
    rc, out, err = s.stop()
    assert rc == 0
    assert "flexdyn explore: stopped" in out
    assert "Traceback" not in err and "Error" not in err
