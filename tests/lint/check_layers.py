#!/usr/bin/env python3
"""The include rules of the tree (docs/architecture.md, "Layers"), checked on every source file.

Dependencies run inward only:
  core (control/core)  <-  control  <-  hal  <-  daemon  <-  tools
Inside hal each library may include only the libraries below it; inside daemon each layer
(src/lib/<layer>/ and include/teleop/daemon/<layer>/) only itself and the layers below it:
  config  <-  loop  <-  exchange  <-  services  <-  app
hal may include from control only the plant model (servo_plant.hpp); nothing in control or hal
includes daemon. A daemon header must live in one of the layer folders.

Usage: check_layers.py [ROOT]   (exit 0 when every include keeps the rules, 1 with one line per
breach: file:line: what it includes and what the rule allows)
"""
import pathlib
import re
import sys

HAL_ALLOWED = {
    "core": {"core"},
    "io": {"core", "io"},
    "can": {"core", "can"},
    "master": {"core", "io", "master"},
    "canopen": {"core", "can", "canopen"},
    "sim": {"core", "can", "canopen", "sim"},
    "openhaptics": {"core", "master"},
}
HAL_CONTROL_ALLOWED = {"servo_plant.hpp"}
DAEMON_LAYERS = ["config", "loop", "exchange", "services", "app"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"teleop/([a-z_]+)/(?:([a-z_]+)/)?([a-z_]+\.hpp)"')


def module_of(rel):
    """(module, sub-part) of a path relative to the root, or None for files with no rule."""
    parts = rel.parts
    if parts[0] == "control":
        return ("core", None) if len(parts) > 1 and parts[1] == "core" else ("control", None)
    if parts[0] == "hal":
        if parts[1] == "include":
            return ("hal", parts[4] if len(parts) > 5 else None)
        if parts[1] == "src":
            return ("hal", parts[2])
    if parts[0] == "daemon":
        if parts[1] == "include":
            return ("daemon", parts[4] if len(parts) > 5 else "")
        if parts[1:3] == ("src", "lib"):
            return ("daemon", parts[3])
        return ("daemon-main", None)
    return None


def breach(mod, part, top, sub, name):
    """The rule an include of teleop/<top>/<sub>/<name> breaks from (mod, part), or None."""
    if mod == "core":
        return None if top == "core" else "core includes only teleop/core"
    if mod == "control":
        return None if top in ("core", "control") else "control includes only core and control"
    if mod == "hal":
        if top == "core":
            return None
        if top == "control":
            if name in HAL_CONTROL_ALLOWED and sub is None:
                return None
            return "hal includes from control only " + ", ".join(sorted(HAL_CONTROL_ALLOWED))
        if top == "daemon":
            return "hal never includes daemon"
        allowed = HAL_ALLOWED.get(part)
        if top == "hal" and allowed is not None and sub not in allowed:
            return f"hal/{part} includes only hal/{{{', '.join(sorted(allowed))}}}"
        return None
    if mod == "daemon":
        if part not in DAEMON_LAYERS:
            return "a daemon header lives in one of " + ", ".join(DAEMON_LAYERS)
        if top == "daemon":
            if sub not in DAEMON_LAYERS:
                return "daemon headers are included from their layer folder"
            if DAEMON_LAYERS.index(sub) > DAEMON_LAYERS.index(part):
                below = DAEMON_LAYERS[: DAEMON_LAYERS.index(part) + 1]
                return f"daemon/{part} includes only daemon/{{{', '.join(below)}}}"
    return None


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".").resolve()
    problems = []
    for path in sorted(root.glob("*/**/*.[ch]pp")):
        rel = path.relative_to(root)
        where = module_of(rel)
        if where is None:
            continue
        mod, part = where
        if mod == "daemon" and rel.parts[1] == "include" and rel.suffix == ".hpp" and not part:
            problems.append(f"{rel}: a daemon header lives in one of {', '.join(DAEMON_LAYERS)}")
            continue
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            top, sub, name = m.groups()
            if top not in ("core", "control", "hal", "daemon"):
                continue
            why = breach(mod, part, top, sub, name)
            if why:
                included = "/".join(x for x in ("teleop", top, sub, name) if x)
                problems.append(f"{rel}:{n}: includes {included}: {why}")
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} include(s) break the layer rules", file=sys.stderr)
        return 1
    print("check_layers: every include keeps the layer rules")
    return 0


if __name__ == "__main__":
    sys.exit(main())
