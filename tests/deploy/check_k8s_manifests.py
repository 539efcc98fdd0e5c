#!/usr/bin/env python3
"""Checks deploy/k8s/ without a cluster (docs/deploy.md, "Kubernetes").

  check_k8s_manifests.py DEPLOY_K8S_DIR RAILSTAB_SERVER_BIN

1. Field names: every object is walked against the API models of Debian's
   python3-kubernetes (when installed), so a misspelt or misplaced field
   fails. The package's models are of Kubernetes 1.22; fields added later
   that the manifests use are listed in NEWER_FIELDS.
2. Against what the server accepts: every flag in the container's args is
   one `railstab-server --help` lists; the --listen port is the container
   port, the Services' target and every probe's gRPC port; the token is a
   Secret mounted read-only where --token-file points; the pod runs as uid
   10001 with no capabilities and a read-only root filesystem; the store
   is on a volume claim mounted at --data; requests and limits are set.

Prints what it checked; exit 1 with one line per problem.
"""
import re
import subprocess
import sys
from pathlib import Path

import yaml

# Fields newer than python3-kubernetes 22 (Kubernetes 1.22): kind -> names.
NEWER_FIELDS = {"V1Probe": {"grpc": {"port": int, "service": str}}}

problems = []


def problem(text):
    problems.append(text)


def check_fields(value, type_name, where, models):
    """Walks `value` against the model `type_name` of kubernetes.client."""
    if type_name.startswith("list["):
        if not isinstance(value, list):
            return problem(f"{where}: a list expected")
        for i, item in enumerate(value):
            check_fields(item, type_name[5:-1], f"{where}[{i}]", models)
        return
    if type_name.startswith("dict("):
        if not isinstance(value, dict):
            return problem(f"{where}: a mapping expected")
        inner = type_name[5:-1].split(", ", 1)[1]
        for key, item in value.items():
            check_fields(item, inner, f"{where}.{key}", models)
        return
    model = getattr(models, type_name, None)
    if model is None:  # str, int, bool, object, datetime
        return
    if not isinstance(value, dict):
        return problem(f"{where}: a mapping ({type_name}) expected")
    by_json = {json: py for py, json in model.attribute_map.items()}
    newer = NEWER_FIELDS.get(type_name, {})
    for key, item in value.items():
        if key in newer:
            for sub in item:
                if sub not in newer[key]:
                    problem(f"{where}.{key}.{sub}: not a field of {type_name}.{key}")
            continue
        if key not in by_json:
            problem(f"{where}.{key}: not a field of {type_name}")
            continue
        check_fields(item, model.openapi_types[by_json[key]], f"{where}.{key}", models)


def server_flags(server_bin):
    text = subprocess.run([server_bin, "--help"], capture_output=True, text=True,
                          check=True).stdout
    return set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", text))


def parse_args(args):
    """['--a=1', '--b', '2', '--c'] -> {'--a': '1', '--b': '2', '--c': None}"""
    out, i = {}, 0
    while i < len(args):
        arg = args[i]
        if not arg.startswith("--"):
            problem(f"args: {arg!r} is not a --flag")
            i += 1
            continue
        if "=" in arg:
            name, value = arg.split("=", 1)
        elif i + 1 < len(args) and not args[i + 1].startswith("--"):
            name, value = arg, args[i + 1]
            i += 1
        else:
            name, value = arg, None
        out[name] = value
        i += 1
    return out


def main():
    k8s_dir, server_bin = Path(sys.argv[1]), sys.argv[2]
    docs = []
    for path in sorted(k8s_dir.glob("*.yaml")):
        if path.name == "kustomization.yaml":
            listed = yaml.safe_load(path.read_text())["resources"]
            others = sorted(p.name for p in k8s_dir.glob("*.yaml") if p.name != path.name)
            if sorted(listed) != others:
                problem(f"kustomization.yaml lists {listed}, the folder has {others}")
            continue
        for doc in yaml.safe_load_all(path.read_text()):
            if doc:
                docs.append((path.name, doc))
    by_kind = {}
    for name, doc in docs:
        by_kind.setdefault(doc.get("kind"), []).append(doc)

    try:
        import kubernetes.client as models
    except ImportError:
        models = None
        print("python3-kubernetes not installed: field names not checked")
    if models:
        for name, doc in docs:
            kind = doc.get("kind", "?")
            type_name = f"V1{kind}"
            if not hasattr(models, type_name):
                problem(f"{name}: kind {kind} not known to the v1 models")
                continue
            check_fields(doc, type_name, f"{name}:{kind}", models)
        print(f"field names of {len(docs)} objects checked against the Kubernetes API models")

    (sts,) = by_kind.get("StatefulSet", [None])
    if sts is None:
        return problem("no StatefulSet")
    spec = sts["spec"]
    pod = spec["template"]["spec"]
    (container,) = pod["containers"]
    flags = server_flags(server_bin)
    if container.get("command") != ["railstab-server"]:
        problem("container command: ['railstab-server'] expected")
    args = parse_args(container.get("args", []))
    for flag in args:
        if flag not in flags:
            problem(f"args: {flag} is not a flag of railstab-server (its --help: "
                    f"{' '.join(sorted(flags))})")
    listen = args.get("--listen") or ""
    match = re.fullmatch(r"(.+):(\d+)", listen)
    if not match or match.group(1) in ("127.0.0.1", "localhost"):
        problem(f"--listen {listen!r}: HOST:PORT on a non-loopback address expected")
        return
    port = int(match.group(2))
    ports = {p["name"]: p["containerPort"] for p in container.get("ports", [])}
    if ports.get("grpc") != port:
        problem(f"container port 'grpc' {ports.get('grpc')} is not the --listen port {port}")
    for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
        grpc = container.get(probe, {}).get("grpc")
        if not grpc or grpc.get("port") != port:
            problem(f"{probe}: a grpc probe on port {port} expected, got {container.get(probe)}")
    for svc in by_kind.get("Service", []):
        for p in svc["spec"]["ports"]:
            if p.get("targetPort") not in ("grpc", port):
                problem(f"Service {svc['metadata']['name']}: targetPort {p.get('targetPort')}")
    headless = [s for s in by_kind.get("Service", []) if s["spec"].get("clusterIP") == "None"]
    if [s["metadata"]["name"] for s in headless] != [spec.get("serviceName")]:
        problem("the StatefulSet's serviceName must be the one headless Service")
    selector = spec["selector"]["matchLabels"]
    for svc in by_kind.get("Service", []):
        if svc["spec"].get("selector") != selector:
            problem(f"Service {svc['metadata']['name']}: selector is not the StatefulSet's")
    if any(spec["template"]["metadata"]["labels"].get(k) != v for k, v in selector.items()):
        problem("the pod template's labels do not match the selector")

    mounts = {m["name"]: m for m in container.get("volumeMounts", [])}
    volumes = {v["name"]: v for v in pod.get("volumes", [])}
    claims = {c["metadata"]["name"] for c in spec.get("volumeClaimTemplates", [])}
    data = args.get("--data")
    data_mount = [m for m in mounts.values() if m["mountPath"] == data]
    if not data or not data_mount or data_mount[0]["name"] not in claims:
        problem(f"--data {data}: must be the mount of a volumeClaimTemplate")
    token_file = args.get("--token-file")
    secrets = {s["metadata"]["name"]: s for s in by_kind.get("Secret", [])}
    found = False
    for m in mounts.values():
        vol = volumes.get(m["name"], {})
        if "secret" in vol and token_file and token_file.startswith(m["mountPath"] + "/"):
            key = token_file[len(m["mountPath"]) + 1:]
            secret = secrets.get(vol["secret"]["secretName"])
            if secret is None:
                problem(f"secret {vol['secret']['secretName']} not among the manifests")
            elif key not in {**secret.get("data", {}), **secret.get("stringData", {})}:
                problem(f"secret {vol['secret']['secretName']} has no key {key}")
            if not m.get("readOnly"):
                problem(f"the token mount {m['mountPath']} must be readOnly")
            found = True
    if not found:
        problem(f"--token-file {token_file}: not in a mounted Secret")

    pod_sc = pod.get("securityContext", {})
    sc = container.get("securityContext", {})
    if pod_sc.get("runAsUser") != 10001 or not pod_sc.get("runAsNonRoot"):
        problem("pod securityContext: runAsNonRoot and runAsUser 10001 expected")
    if sc.get("capabilities", {}).get("drop") != ["ALL"]:
        problem("container securityContext: capabilities.drop [ALL] expected")
    if sc.get("allowPrivilegeEscalation") is not False:
        problem("container securityContext: allowPrivilegeEscalation false expected")
    if sc.get("readOnlyRootFilesystem") is not True:
        problem("container securityContext: readOnlyRootFilesystem true expected")
    elif "/tmp" not in {m["mountPath"] for m in mounts.values()}:
        problem("read-only root filesystem: /tmp must be a volume (SQLite's temporary files)")
    resources = container.get("resources", {})
    for part in ("requests", "limits"):
        for what in ("cpu", "memory"):
            if what not in resources.get(part, {}):
                problem(f"resources.{part}.{what} missing")
    grace = float(args.get("--grace") or 10)
    if pod.get("terminationGracePeriodSeconds", 30) <= grace:
        problem(f"terminationGracePeriodSeconds must exceed --grace {grace}")
    print(f"StatefulSet checked against railstab-server --help ({len(args)} flags, port {port})")


if __name__ == "__main__":
    main()
    for line in problems:
        print("PROBLEM:", line)
    sys.exit(1 if problems else 0)
