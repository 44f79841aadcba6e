#!/usr/bin/env python3
"""The layer check of `make lint`: imports in `src/` point only down the layer order

    model <- data <- estimate <- plan <- control <- sim <- robust <- presets <- wasm

(a module may use `crate::<layer>` only for layers left of its own; `presets` is a leaf that
no core module imports; `wasm` converts and may use everything; `error` is below all).
Comments and `#[cfg(test)]` code are not checked (tests may build their fixtures from the
presets).

    python3 scripts/check_layers.py [SRC_DIR]     # default: src; exit 1 on an upward import
    python3 scripts/check_layers.py --self-test   # the fixtures in scripts/layers_fixture/
    python3 scripts/check_layers.py --layout README.md   # the README's Layout table against the tree

The layout check: every path the Layout table names exists (a row `src/x/` names paths inside
`src/x/` as `sub/` or `file.rs`, other rows name paths from the repository root), and every
folder under `src/` is named (as a row or inside its parent's row).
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


def layout_problems(readme_text, root):
    """What the README's Layout table names that does not exist, and the src/ folders it misses."""
    m = re.search(r"^## Layout\n(.*?)(?=^## |\Z)", readme_text, re.S | re.M)
    if not m:
        return ["the README has no ## Layout section"]
    problems, named = [], set()
    for row in m.group(1).splitlines():
        cells = [c.strip() for c in row.strip().strip("|").split("|")]
        if len(cells) < 2 or not cells[0].startswith("`"):
            continue
        heads = re.findall(r"`([^`]+)`", cells[0])
        for head in heads:
            named.add(head.rstrip("/"))
            if not os.path.exists(os.path.join(root, head)):
                problems.append(f"Layout row `{head}`: no such path")
        base = heads[0] if len(heads) == 1 and heads[0].startswith("src/") else None
        for token in re.findall(r"`([^`]+)`", "|".join(cells[1:])):
            if not re.fullmatch(r"[\w.-]+(/[\w.-]+)*/|[\w.-]+(/[\w.-]+)*\.(rs|py|mjs|json)", token) \
                    or token.startswith(("pkg/", "target/")):  # build output, not in the tree
                continue
            where = base if base and not token.startswith(("src/", "tests/", "scripts/")) else None
            path = os.path.join(where, token) if where else token
            if where or "/" in token.rstrip("/"):
                named.add(path.rstrip("/"))
                if not os.path.exists(os.path.join(root, path)):
                    problems.append(f"Layout row `{heads[0]}` names `{token}`: no {path}")
    for dirpath, dirs, _ in os.walk(os.path.join(root, "src")):
        for d in sorted(dirs):
            rel = os.path.relpath(os.path.join(dirpath, d), root).replace(os.sep, "/")
            if rel not in named:
                problems.append(f"{rel}/ is not in the README's Layout table")
    return problems


def self_test():
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "layers_fixture")
    bad = violations(os.path.join(here, "up", "src"))
    good = violations(os.path.join(here, "ok", "src"))
    assert len(bad) == 2, f"the upward fixture must give 2 violations, got {bad}"
    assert any("`model` uses `crate::plan`" in b for b in bad), bad
    assert any("`data` uses `crate::presets`" in b for b in bad), bad
    assert good == [], f"the downward fixture must pass, got {good}"
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    with open(os.path.join(root, "README.md"), encoding="utf-8") as f:
        readme = f.read()
    assert layout_problems(readme, root) == [], layout_problems(readme, root)
    missing = layout_problems(readme.replace("`traffic/`", "traffic"), root)
    assert any("src/plan/traffic/ is not in" in p for p in missing), missing
    ghost = layout_problems(readme.replace("`spatial/`", "`spatial/`, `ghost.rs`", 1), root)
    assert any("no src/plan/ghost.rs" in p for p in ghost), ghost
    print("check_layers self-test: ok")


def main():
    if sys.argv[1:] == ["--self-test"]:
        self_test()
        return 0
    if len(sys.argv) == 3 and sys.argv[1] == "--layout":
        root = os.path.dirname(os.path.abspath(sys.argv[2]))
        with open(sys.argv[2], encoding="utf-8") as f:
            problems = layout_problems(f.read(), root)
        for p in problems:
            print(f"{sys.argv[2]}: {p}", file=sys.stderr)
        if problems:
            return 1
        print("layout table ok")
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
