#!/usr/bin/env python3
"""schema/openapi.yaml against the server that installs the routes (issue 32: one source of truth).

  test_openapi.py --bin BUILD/bin --source REPO [routes|examples|live]

routes:   the routes dilatancy-server installs (`--list-routes`: method and path pattern) and
          the OpenAPI document's paths and methods, both ways: none missing from either.
examples: every documented example (a component schema's `example`, a JSON request's or
          response's `example` or `examples`) valid under its schema (OpenAPI 3.0 read as JSON
          Schema: `nullable`, boolean exclusive bounds and `$ref` to components translated).
live:     a real server on loopback with a real worker, a tiny sweep and a tiny campaign run to
          done; every JSON GET answer (and the POSTs the test makes) valid under its documented
          200/201 schema; each documented example of a 200/201 JSON answer has the keys of the
          live answer of the same route (no key documented that the server does not send, none
          sent that the example leaves out).

Needs PyYAML and jsonschema (Debian: python3-yaml, python3-jsonschema); exits 77 (skip) without
them. Every wait is bounded; the server is stopped at the end, also on failure.
"""
import argparse
import copy
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

try:
    import yaml
    import jsonschema
except ImportError as e:  # pragma: no cover
    print("skip: %s (install python3-yaml and python3-jsonschema)" % e)
    sys.exit(77)

FAILURES = []


def fail(text):
    FAILURES.append(text)
    print("FAIL " + text)


# ---- OpenAPI 3.0 schemas as JSON Schema (draft 7) ------------------------------------------

def to_json_schema(node):
    if isinstance(node, list):
        return [to_json_schema(v) for v in node]
    if not isinstance(node, dict):
        return node
    out = {}
    for k, v in node.items():
        if k == "$ref":
            out["$ref"] = v.replace("#/components/schemas/", "#/definitions/")
        elif k in ("example", "examples", "nullable", "format", "xml", "discriminator", "externalDocs",
                   "deprecated", "readOnly", "writeOnly"):
            continue
        elif k == "properties":
            out[k] = {name: to_json_schema(s) for name, s in v.items()}
        else:
            out[k] = to_json_schema(v)
    for bound, limit in (("exclusiveMinimum", "minimum"), ("exclusiveMaximum", "maximum")):
        if out.get(bound) is True:
            out[bound] = out.pop(limit)
        elif out.get(bound) is False:
            del out[bound]
    if node.get("nullable") is True:
        return {"anyOf": [out, {"type": "null"}]}
    return out


class Schemas:
    def __init__(self, doc):
        self.doc = doc
        self.definitions = {name: to_json_schema(s) for name, s in doc.get("components", {}).get("schemas", {}).items()}

    def resolve(self, node):  # a response or parameter $ref to its target
        while isinstance(node, dict) and "$ref" in node and not node["$ref"].startswith("#/components/schemas/"):
            target = self.doc
            for part in node["$ref"].lstrip("#/").split("/"):
                target = target[part]
            node = target
        return node

    def errors(self, schema, value):
        full = dict(to_json_schema(schema))
        full["definitions"] = self.definitions
        validator = jsonschema.Draft7Validator(full)
        return sorted(("%s: %s" % ("/".join(map(str, e.absolute_path)) or "(top)", e.message))
                      for e in validator.iter_errors(value))


def operations(doc):
    for path, item in doc["paths"].items():
        for method, op in item.items():
            if method in ("get", "post", "put", "patch", "delete"):
                yield path, method.upper(), op


def json_media(schemas, container):
    container = schemas.resolve(container) or {}
    return (container.get("content") or {}).get("application/json")


# ---- routes -----------------------------------------------------------------------------------

def installed_routes(bin_dir):
    tmp = tempfile.mkdtemp(prefix="openapi-routes-")
    try:
        out = subprocess.run([os.path.join(bin_dir, "dilatancy-server"), "--db", os.path.join(tmp, "r.sqlite"),
                              "--list-routes", "--quiet"], capture_output=True, text=True, timeout=60)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if out.returncode != 0:
        raise SystemExit("dilatancy-server --list-routes exited %d: %s" % (out.returncode, out.stderr))
    return [json.loads(line) for line in out.stdout.splitlines() if line.strip()]


def normalise_pattern(pattern):  # "/api/jobs/(\d+)/snapshot" -> "/api/jobs/{}/snapshot"
    return pattern.replace(r"(\d+)", "{}").replace("\\.", ".")


def normalise_path(path):  # "/api/jobs/{id}/snapshot" -> "/api/jobs/{}/snapshot"
    return re.sub(r"\{[^}]+\}", "{}", path)


def check_routes(bin_dir, doc):
    routes = installed_routes(bin_dir)
    served = {(r["method"], normalise_pattern(r["pattern"])) for r in routes}
    documented = {(m, normalise_path(p)) for p, m, _ in operations(doc)}
    for m, p in sorted(served - documented):
        fail("routes: %s %s is installed but not in schema/openapi.yaml" % (m, p))
    for m, p in sorted(documented - served):
        fail("routes: %s %s is in schema/openapi.yaml but the server installs no such route" % (m, p))
    print("routes: %d installed, %d documented, %d in both" % (len(served), len(documented), len(served & documented)))


# ---- examples ---------------------------------------------------------------------------------

def documented_examples(schemas, doc):
    """(where, schema, value, route, status) for every example."""
    for name, s in doc.get("components", {}).get("schemas", {}).items():
        if "example" in s:
            yield "components.schemas.%s.example" % name, s, s["example"], None, None
    for path, method, op in operations(doc):
        route = (method, path)
        media = json_media(schemas, op.get("requestBody") or {})
        for where, value in media_examples(media):
            yield "%s %s request %s" % (method, path, where), media.get("schema", {}), value, None, None
        for status, response in (op.get("responses") or {}).items():
            media = json_media(schemas, response)
            for where, value in media_examples(media):
                yield "%s %s %s %s" % (method, path, status, where), media.get("schema", {}), value, route, status


def media_examples(media):
    if not media:
        return
    if "example" in media:
        yield "example", media["example"]
    for key, ex in (media.get("examples") or {}).items():
        if isinstance(ex, dict) and "value" in ex:
            yield "examples.%s" % key, ex["value"]


def check_examples(schemas, doc):
    n = 0
    for where, schema, value, _, _ in documented_examples(schemas, doc):
        n += 1
        for e in schemas.errors(schema, value):
            fail("examples: %s: %s" % (where, e))
    print("examples: %d documented examples checked against their schemas" % n)


# ---- live -------------------------------------------------------------------------------------

class Server:
    def __init__(self, bin_dir, tmp):
        self.port_file = os.path.join(tmp, "port")
        self.log = open(os.path.join(tmp, "server.log"), "w")
        self.proc = subprocess.Popen([os.path.join(bin_dir, "dilatancy-server"), "--db", os.path.join(tmp, "live.sqlite"),
                                      "--host", "127.0.0.1", "--port", "0", "--port-file", self.port_file,
                                      "--workers", "1", "--quiet"], stdout=self.log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 60
        while not (os.path.exists(self.port_file) and open(self.port_file).read().strip()):
            if self.proc.poll() is not None:
                raise SystemExit("the server exited %s before listening" % self.proc.returncode)
            if time.monotonic() > deadline:
                raise SystemExit("the server wrote no port file in 60 s")
            time.sleep(0.05)
        self.base = "http://127.0.0.1:%s" % open(self.port_file).read().strip()

    def call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"} if data else {})
        try:
            with urllib.request.urlopen(req, timeout=30) as r:
                return r.status, r.read()
        except urllib.error.HTTPError as e:
            return e.code, e.read()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()


TINY = {"n": 64, "frequency": 0.01, "transient_cycles": 1, "measured_cycles": 2, "samples_per_cycle": 10,
        "growth_steps": 1000}


def wait_done(server, path, seconds=120):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        status, body = server.call("GET", path)
        state = json.loads(body).get("state") if status == 200 else None
        if state in ("done", "failed", "cancelled"):
            if state != "done":
                raise SystemExit("%s ended %s" % (path, state))
            return
        time.sleep(0.2)
    raise SystemExit("%s not done in %d s" % (path, seconds))


def check_live(bin_dir, schemas, doc):
    tmp = tempfile.mkdtemp(prefix="openapi-live-")
    server = Server(bin_dir, tmp)
    answers = {}  # (METHOD, openapi path) -> parsed JSON answer

    def record(method, template, path, body=None, want=(200,)):
        status, raw = server.call(method, path, body)
        if status not in want:
            fail("live: %s %s answered %d: %s" % (method, path, status, raw[:300]))
            return None
        value = json.loads(raw)
        op = doc["paths"][template][method.lower()]
        media = json_media(schemas, op["responses"].get(str(status)) or {})
        if media is None:
            fail("live: %s %s: no JSON schema documented for %d" % (method, template, status))
        else:
            for e in schemas.errors(media.get("schema", {}), value):
                fail("live: %s %s (%d): %s" % (method, path, status, e))
        answers[(method, template)] = value
        return value

    try:
        created = record("POST", "/api/sweeps", "/api/sweeps",
                         {"name": "openapi live", "preset": "draft", "params": TINY, "pressure": [2e-3],
                          "gamma": [1e-2], "mu": [0.5, 1], "seeds": 2}, want=(201,))
        sid = created["id"]
        wait_done(server, "/api/sweeps/%d" % sid)
        campaign = record("POST", "/api/campaigns", "/api/campaigns",
                          {"kind": "paper", "name": "openapi campaign", "preset": "draft", "params": TINY, "seeds": 2,
                           "parts": [{"figure": "2", "pressure": [2e-3], "mu": [0.5, 1], "gamma": [1e-2, 0.1]}]},
                          want=(201,))
        cid = campaign["id"]
        wait_done(server, "/api/campaigns/%d" % cid)
        record("GET", "/api/health", "/api/health")
        record("GET", "/api/presets", "/api/presets")
        record("GET", "/api/sweeps", "/api/sweeps")
        record("GET", "/api/sweeps/{id}", "/api/sweeps/%d" % sid)
        jobs = record("GET", "/api/sweeps/{id}/jobs", "/api/sweeps/%d/jobs" % sid)
        record("PATCH", "/api/sweeps/{id}", "/api/sweeps/%d" % sid, {"priority": 3})
        record("GET", "/api/campaigns", "/api/campaigns")
        record("GET", "/api/campaigns/{id}", "/api/campaigns/%d" % cid)
        record("GET", "/api/campaigns/{id}/report", "/api/campaigns/%d/report" % cid)
        jid = jobs["jobs"][0]["id"]
        record("GET", "/api/jobs/{id}", "/api/jobs/%d" % jid)
        record("GET", "/api/jobs/{id}/snapshot", "/api/jobs/%d/snapshot" % jid)
        record("GET", "/api/results", "/api/results?sweep=%d" % sid)
        record("GET", "/api/results/aggregate", "/api/results/aggregate?sweep=%d" % sid)
        fields = record("GET", "/api/result-fields", "/api/result-fields")
        # The table of result fields (issue 31) is the documented row's: every field a required
        # key of ResultRow and of AggregateGroup, in the table's order after the point.
        names = [f["name"] for f in (fields or {}).get("fields", [])]
        for schema_name in ("ResultRow", "AggregateGroup"):
            required = doc["components"]["schemas"][schema_name]["required"]
            missing = [n for n in names if n not in required]
            if missing:
                fail("live: %s does not require the result fields %s of GET /api/result-fields" % (schema_name, missing))
        row_keys = list(doc["components"]["schemas"]["ResultRow"]["properties"])
        if [k for k in row_keys if k in names] != names:
            fail("live: ResultRow's properties hold the result fields in another order than the table: %s" % row_keys)
        live_rows = answers.get(("GET", "/api/results"), {}).get("results", [])
        for r in live_rows:
            for n in names:
                if n not in r:
                    fail("live: a results row lacks the result field %s" % n)
        record("POST", "/api/sweeps/{id}/cancel", "/api/sweeps/%d/cancel" % sid)
    finally:
        server.stop()
        shutil.rmtree(tmp, ignore_errors=True)

    # Each documented example of a JSON answer has the live answer's keys (top level).
    compared = 0
    for where, _, value, route, status in documented_examples(schemas, doc):
        live = answers.get(route) if route else None
        if live is None or status not in ("200", "201") or not isinstance(value, dict) or not isinstance(live, dict):
            continue
        compared += 1
        missing, extra = sorted(set(live) - set(value)), sorted(set(value) - set(live))
        if missing or extra:
            fail("live: %s: the example lacks %s and has %s that the live answer does not" % (where, missing, extra))
    # And each component's example against the live values its schema describes, wherever a
    # live answer holds one (a preset in GET /api/presets, the SweepCreated of POST /api/sweeps…).
    components = doc.get("components", {}).get("schemas", {})
    seen = {}
    for (method, template), value in answers.items():
        op = doc["paths"][template][method.lower()]
        for status in ("200", "201"):
            media = json_media(schemas, op["responses"].get(status) or {})
            if media:
                collect_components(media.get("schema", {}), value, components, seen)
    # A request's schema (a body people send, echoed back as given, e.g. a sweep's spec) is
    # partial by design: its examples are checked against the schema only.
    requested = set()
    for _, _, op in operations(doc):
        media = json_media(schemas, op.get("requestBody") or {})
        if media:
            referenced_components(media.get("schema", {}), components, requested)
    for name, lives in sorted(seen.items()):
        example = components[name].get("example")
        if not isinstance(example, dict) or name in requested:
            continue
        compared += 1
        union = set().union(*(set(v) for v in lives))
        extra = sorted(set(example) - union)
        always = set.intersection(*(set(v) for v in lives))
        missing = sorted(always - set(example))
        if missing or extra:
            fail("live: components.schemas.%s.example lacks %s and has %s that no live %s has" % (name, missing, extra, name))
    print("live: %d answers checked against their schemas, %d documented examples against a live answer" %
          (len(answers), compared))


def referenced_components(schema, components, out):
    """Every component schema reachable from `schema`."""
    if isinstance(schema, dict):
        ref = schema.get("$ref", "")
        if ref.startswith("#/components/schemas/"):
            name = ref.rsplit("/", 1)[1]
            if name not in out:
                out.add(name)
                referenced_components(components.get(name, {}), components, out)
        for v in schema.values():
            referenced_components(v, components, out)
    elif isinstance(schema, list):
        for v in schema:
            referenced_components(v, components, out)


def collect_components(schema, value, components, seen, depth=0):
    """Records, per component schema with an example, the live dict values it describes."""
    if depth > 20 or not isinstance(schema, dict):
        return
    ref = schema.get("$ref", "")
    if ref.startswith("#/components/schemas/"):
        name = ref.rsplit("/", 1)[1]
        target = components.get(name, {})
        if isinstance(value, dict) and "example" in target:
            seen.setdefault(name, []).append(value)
        collect_components(target, value, components, seen, depth + 1)
        return
    for key in ("anyOf", "oneOf", "allOf"):
        for sub in schema.get(key, []):
            collect_components(sub, value, components, seen, depth + 1)
    if isinstance(value, dict):
        for key, sub in (schema.get("properties") or {}).items():
            if key in value:
                collect_components(sub, value[key], components, seen, depth + 1)
    if isinstance(value, list) and isinstance(schema.get("items"), dict):
        for item in value:
            collect_components(schema["items"], item, components, seen, depth + 1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("what", choices=["routes", "examples", "live"])
    a = ap.parse_args()
    doc = yaml.safe_load(open(os.path.join(a.source, "schema", "openapi.yaml")))
    schemas = Schemas(doc)
    {"routes": lambda: check_routes(a.bin, doc), "examples": lambda: check_examples(schemas, doc),
     "live": lambda: check_live(a.bin, schemas, doc)}[a.what]()
    if FAILURES:
        print("%d failure(s)" % len(FAILURES))
        sys.exit(1)
    print("ok")


if __name__ == "__main__":
    main()
