#!/usr/bin/env python3
"""The layer check of `make lint`: imports in `src/` point only down the layer order

    model <- data <- estimate <- plan <- control <- sim <- robust <- presets <- wasm

(a module may use `crate::<layer>` only for layers left of its own; `presets` is a leaf that
no core module imports; `wasm` converts and may use everything; `error` is below all).
Comments and `#[cfg(test)]` code are not checked (tests may build their fixtures from the
presets).

    python3 scripts/check_layers.py [SRC_DIR]     # default: src; exit 1 on an upward import
    python3 scripts/check_layers.py --self-test   # the fixtures in scripts/layers_fixture/
"""
import os
import re
import sys

ORDER = ["model", "data", "estimate", "plan", "control", "sim", "robust", "presets", "wasm"]
REF = re.compile(r"\bcrate::(\w+)")
GROUP = re.compile(r"\bcrate::\{([^}]*)\}", re.S)


def layer_of(path, src):
    rel = os.path.relpath(path, src).split(os.sep)
    name = rel[0][:-3] if rel[0].endswith(".rs") else rel[0]
    return name if name in ORDER else None


def code_lines(text):
    """(line number, code) of the non-comment, non-test lines."""
    out = []
    for no, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if stripped.startswith("#[cfg(test)]"):
            break
        if stripped.startswith("//"):
            continue
        out.append((no, line.split("//", 1)[0]))
    return out


def violations(src):
    found = []
    for root, _, files in os.walk(src):
        for f in sorted(files):
            if not f.endswith(".rs"):
                continue
            path = os.path.join(root, f)
            me = layer_of(path, src)
            if me is None:
                continue
            lines = code_lines(open(path, encoding="utf-8").read())
            text = "\n".join(code for _, code in lines)
            used = set(REF.findall(text))
            for group in GROUP.findall(text):
                used.update(re.findall(r"(?:^|,)\s*(\w+)", group))
            for target in sorted(used):
                if target not in ORDER or target == me:
                    continue
                if ORDER.index(target) > ORDER.index(me):
                    no = next(n for n, c in lines if re.search(rf"\b{target}\b", c) and "crate" in c
                              or re.search(rf"crate::{target}\b", c))
                    found.append(f"{path}:{no}: `{me}` uses `crate::{target}`, a layer above it")
    return found


def self_test():
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "layers_fixture")
    bad = violations(os.path.join(here, "up", "src"))
    good = violations(os.path.join(here, "ok", "src"))
    assert len(bad) == 2, f"the upward fixture must give 2 violations, got {bad}"
    assert any("`model` uses `crate::plan`" in b for b in bad), bad
    assert any("`data` uses `crate::presets`" in b for b in bad), bad
    assert good == [], f"the downward fixture must pass, got {good}"
    print("check_layers self-test: ok")


def main():
    if sys.argv[1:] == ["--self-test"]:
        self_test()
        return 0
    src = sys.argv[1] if len(sys.argv) > 1 else "src"
    found = violations(src)
    for v in found:
        print(v, file=sys.stderr)
    if found:
        print(f"{len(found)} upward import(s); layers: {' <- '.join(ORDER)}", file=sys.stderr)
        return 1
    print(f"layers ok: {' <- '.join(ORDER)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
