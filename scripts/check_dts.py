#!/usr/bin/env python3
"""Checks the hand-written TypeScript declarations (`src/wasm/types.rs`) against the serde types
of the Rust core, so that they cannot drift.

For every struct or enum under `src/` that derives `Serialize` or `Deserialize`:

- it must be declared in the TypeScript under its own name (or the name in `RENAMED`), or be
  listed in `NOT_DECLARED` with the reason it does not cross the boundary as itself;
- a struct's fields, as serde writes them (`rename_all`, `rename`, `skip`), must be the
  interface's members (with those of the interfaces it `extends`), none missing, none extra;
- a field serde may leave out of its output (`skip_serializing_if`) must be optional (`?`) in
  the TypeScript; a member optional in the TypeScript must be one serde accepts missing
  (`default`, an `Option`, or left out of the output); a field that serialises `None` as null
  (an `Option` without `skip_serializing_if`) must allow `null`;
- a comment must not state a default value (`default 0`, `defaults: …`): the Rust docs are the
  one place, and the TypeScript says `default: see <RustType>`;
- a unit-only enum must be a string union with exactly its variants' names; an internally
  tagged enum (`tag = "…"`) a union whose tags are exactly its variants' names; an open union
  (`(string & {})`) is a mismatch, as it hides a missing name.

Run `python3 scripts/check_dts.py src` (exit 1 on a mismatch, listing each) or
`python3 scripts/check_dts.py --self-test` (plants drifts in a copy of the declarations and
requires each to be found).
"""

import os
import re
import sys

TS_FILE = os.path.join("wasm", "types.rs")

# Rust type → the TypeScript declaration that describes it under another name, or
# "Interface.member" where the declaration writes it inline (an object type, possibly in an
# array or with `| null`, or a string union).
RENAMED = {
    "PlantJson": "TruthPlant",
    "RouteWire": "Route",
    "PhysicalJson": "TruckParams",
    "Candidate": "FitCandidate",
    "WarningCode": "RouteWarningCode",
    "RealLog": "RealLogKind",
    "plan/options.rs::Method": "Method",
    "estimate/spec.rs::Method": "FitSpec.method",
    "Bound": "FitSpec.bounds",
    "FixedParam": "FitSpec.fixed",
    "Selection": "FitSpec.selection",
    "CustomCycle": "LogGenOptions.customCycle",
    "InputNoise": "LogGenOptions.inputNoise",
    "SlopeProfile": "LogGenOptions.slope",
    "DroppedTerm": "FitReport.dropped",
    "EfficiencyFit": "FitReport.efficiency",
    "FitStatus": "FitReport.status",
    "ImpliedPhysics": "FitReport.implied",
    "InverseCoefficient": "FitReport.inverseForm",
    "ParamEstimate": "FitReport.inputLag",
    "PhysicsCheck": "FitReport.physics",
    "EvObjective": "EvPresetOptions.objective",
    "Format": "LogOptions.format",
    "PowerUnit": "LogOptions.powerUnit",
    "SlopeUnit": "LogOptions.slopeUnit",
    "SpeedUnit": "LogOptions.speedUnit",
    "TimeUnit": "LogOptions.timeUnit",
    "LimitSign": "RouteOptions.speedLimits",
    "RouteColumns": "RouteOptions.columns",
    "Objective": "PlanOptions.objective",
    "PayloadNote": "Plan.payload",
    "ReferenceGap": "Plan.reference",
    "Pole": "GainPoint.poles",
    "TripSegment": "Trip.segments",
    "VehicleKind": "LogInspection.kind",
}

# Serde types that do not cross the boundary as themselves, with why.
NOT_DECLARED = {
    "SimRequest": "built by `simulate` from `SimulateArgs`; never read from or written to JS",
}

# Accepted differences: (Rust type, field or variant) → why.
ACCEPTED = {
    ("PhysicalJson", "radius"): "required with kind \"truck\" (TruckParams), absent with \"car\" (CarParams)",
    ("RouteFormat", "auto"): "an imported route's format is never auto; RouteOptions.format is \"auto\" | RouteFormat",
}


def camel(snake):
    head, *rest = snake.split("_")
    return head + "".join(w[:1].upper() + w[1:] for w in rest)


def rename(name, rule, variant):
    """The serialised name of a field (snake_case) or a variant (PascalCase) under `rule`."""
    if rule is None:
        return name
    if variant:
        words = re.findall(r"[A-Z][a-z0-9]*|[a-z0-9]+", name)
        snake = "_".join(w.lower() for w in words)
    else:
        snake = name
    if rule == "camelCase":
        return camel(snake)
    if rule == "snake_case":
        return snake
    if rule == "lowercase":
        return name.lower()
    if rule == "SCREAMING_SNAKE_CASE":
        return snake.upper()
    if rule == "kebab-case":
        return snake.replace("_", "-")
    raise ValueError(f"unknown rename_all rule {rule!r}")


def serde_args(attrs):
    """The `key = "value"` and bare keys of a list of `#[serde(...)]` attribute bodies."""
    out = {}
    for body in attrs:
        for m in re.finditer(r'(\w+)\s*(?:=\s*"([^"]*)")?', body):
            out.setdefault(m.group(1), m.group(2) if m.group(2) is not None else True)
    return out


def matching(text, start, open_ch="{", close_ch="}"):
    """Index just past the bracket that closes the one at `start`."""
    depth = 0
    for i in range(start, len(text)):
        c = text[i]
        if c == open_ch:
            depth += 1
        elif c == close_ch:
            depth -= 1
            if depth == 0:
                return i + 1
    raise ValueError("unbalanced brackets")


def strip_rust_comments(text):
    text = re.sub(r"//[^\n]*", "", text)
    return re.sub(r"/\*.*?\*/", "", text, flags=re.S)


ITEM = re.compile(
    r"((?:#\[[^\]]*(?:\[[^\]]*\][^\]]*)*\]\s*)+)"  # attributes
    r"(?:pub(?:\([^)]*\))?\s+)?(struct|enum)\s+(\w+)(?:<[^>{]*>)?\s*([{(;])"
)


def split_top(body, sep=","):
    """Splits `body` at `sep` outside brackets."""
    parts, depth, cur = [], 0, ""
    for c in body:
        if c in "<([{":
            depth += 1
        elif c in ">)]}":
            depth -= 1
        if c == sep and depth == 0:
            parts.append(cur)
            cur = ""
        else:
            cur += c
    if cur.strip():
        parts.append(cur)
    return parts


def leading_attrs(chunk):
    """(serde attribute bodies, rest) of a field or variant chunk."""
    serde, rest = [], chunk.strip()
    while rest.startswith("#["):
        end = matching(rest, 1, "[", "]")
        attr = rest[2 : end - 1]
        m = re.match(r"serde\((.*)\)\s*$", attr, re.S)
        if m:
            serde.append(m.group(1))
        rest = rest[end:].strip()
    return serde, rest


def rust_types(src_dir):
    """Every serde struct and enum under `src_dir`: name → description."""
    types = {}
    for root, _, files in os.walk(src_dir):
        for f in sorted(files):
            if not f.endswith(".rs"):
                continue
            path = os.path.join(root, f)
            text = strip_rust_comments(open(path, encoding="utf-8").read())
            for m in ITEM.finditer(text):
                attrs = m.group(1)
                derive = " ".join(re.findall(r"#\[derive\(([^)]*)\)\]", attrs))
                if "Serialize" not in derive and "Deserialize" not in derive:
                    continue
                container = serde_args(re.findall(r"#\[serde\((.*?)\)\]", attrs, re.S))
                kind, name, opener = m.group(2), m.group(3), m.group(4)
                item = {"kind": kind, "file": path, "serde": container, "fields": [], "variants": []}
                if opener == "{":
                    start = m.end() - 1
                    body = text[start + 1 : matching(text, start) - 1]
                    for chunk in split_top(body):
                        sattrs, rest = leading_attrs(chunk)
                        args = serde_args(sattrs)
                        if kind == "struct":
                            fm = re.match(r"(?:pub(?:\([^)]*\))?\s+)?(\w+)\s*:\s*(.+)$", rest, re.S)
                            if not fm:
                                continue
                            item["fields"].append({"name": fm.group(1), "type": " ".join(fm.group(2).split()), "serde": args})
                        else:
                            vm = re.match(r"(\w+)\s*(.*)$", rest, re.S)
                            if vm:
                                item["variants"].append({"name": vm.group(1), "unit": not vm.group(2).strip(), "serde": args, "payload": vm.group(2)})
                else:
                    item["tuple"] = True
                key = name
                if key in types:
                    key = f"{os.path.relpath(path, src_dir)}::{name}"
                    first = types.pop(name)
                    types[f"{os.path.relpath(first['file'], src_dir)}::{name}"] = first
                elif any(k.endswith("::" + name) for k in types):
                    key = f"{os.path.relpath(path, src_dir)}::{name}"
                item["name"] = name
                types[key] = item
    return types


def crossing(types, src_dir):
    """The serde types that cross the JS boundary: those named in `src/wasm/` and every serde
    type reachable from them through field and variant types (a `try_from`/`into` shape
    included)."""
    wasm = ""
    for f in sorted(os.listdir(os.path.join(src_dir, "wasm"))):
        if f.endswith(".rs") and f != "types.rs":
            wasm += strip_rust_comments(open(os.path.join(src_dir, "wasm", f), encoding="utf-8").read())
    by_name = {}
    for key, item in types.items():
        by_name.setdefault(item["name"], []).append(key)

    def refs(text):
        out = []
        for ident in re.findall(r"\b[A-Z]\w*", text):
            out += by_name.get(ident, [])
        return out

    todo = refs(wasm)
    seen = set()
    while todo:
        key = todo.pop()
        if key in seen:
            continue
        seen.add(key)
        item = types[key]
        text = " ".join(f["type"] for f in item["fields"])
        text += " ".join(v.get("payload", "") for v in item["variants"])
        for k in ("try_from", "from", "into"):
            if isinstance(item["serde"].get(k), str):
                text += " " + item["serde"][k].split("::")[-1]
        todo += refs(text)
    return seen


def strip_ts_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def ts_members(body):
    """(name, optional, type text) of each member of an interface body."""
    members, depth, i, n = [], 0, 0, len(body)
    while i < n:
        c = body[i]
        if c in "{[(<":
            depth += 1
        elif c in "}])>":
            depth -= 1
        elif depth == 0:
            m = re.match(r"(\w+)(\?)?\s*:", body[i:])
            if m and (i == 0 or not (body[i - 1].isalnum() or body[i - 1] == "_")):
                j, d = i + m.end(), 0
                while j < n:
                    ch = body[j]
                    if ch in "{[(<":
                        d += 1
                    elif ch in "}])>":
                        d -= 1
                    elif ch in ";\n" and d == 0:
                        break
                    j += 1
                members.append((m.group(1), bool(m.group(2)), body[i + m.end() : j].strip()))
                i = j
                continue
        i += 1
    return members


def ts_declarations(text):
    """Interfaces (name → {members, extends}) and type aliases (name → text) of a .d.ts."""
    text = strip_ts_comments(text)
    interfaces, aliases = {}, {}
    for m in re.finditer(r"export interface (\w+)(?:\s+extends\s+([\w\s,<>]+?))?\s*\{", text):
        end = matching(text, m.end() - 1)
        body = text[m.end() : end - 1]
        parents = [p.strip() for p in (m.group(2) or "").split(",") if p.strip()]
        interfaces[m.group(1)] = {"members": ts_members(body), "extends": parents}
    for m in re.finditer(r"export type (\w+)\s*=", text):
        j, d = m.end(), 0
        while j < len(text):
            ch = text[j]
            if ch in "{[(<":
                d += 1
            elif ch in "}])>":
                d -= 1
            elif ch == ";" and d == 0:
                break
            j += 1
        aliases[m.group(1)] = text[m.end() : j]
    return interfaces, aliases


def all_members(name, interfaces, aliases):
    """Members of interface `name` with those it extends (an alias of an interface counts)."""
    if name in aliases and name not in interfaces:
        target = aliases[name].strip()
        return all_members(target, interfaces, aliases) if target in interfaces else None
    if name not in interfaces:
        return None
    out = {}
    for parent in interfaces[name]["extends"]:
        for mem in all_members(parent, interfaces, aliases) or []:
            out[mem[0]] = mem
    for mem in interfaces[name]["members"]:
        out[mem[0]] = mem
    return list(out.values())


def resolve(ts, interfaces, aliases, want_struct):
    """The members (`want_struct`) or the union text of declaration `ts`, which may be
    "Interface.member" for an inline type; None when there is no such declaration."""
    if "." not in ts:
        if want_struct:
            return all_members(ts, interfaces, aliases)
        return aliases.get(ts)
    iface, member = ts.split(".", 1)
    mem = {m[0]: m for m in all_members(iface, interfaces, aliases) or []}.get(member)
    if mem is None:
        return None
    ty = mem[2]
    if not want_struct:
        return ty
    if "{" not in ty:
        return all_members(re.sub(r"\[\]|\|\s*null", "", ty).strip(), interfaces, aliases)
    start = ty.index("{")
    return ts_members(ty[start + 1 : matching(ty, start) - 1])


def top_level_strings(alias):
    """String literals of a union outside braces, and the `tag: "x"` values inside."""
    flat, d = "", 0
    for ch in alias:
        if ch in "{[(<":
            d += 1
        elif ch in "}])>":
            d -= 1
        elif d == 0:
            flat += ch
    return set(re.findall(r'"([^"]*)"', flat))


STATED_DEFAULT = re.compile(
    r"\b[Dd]efaults?\b\s*(?::(?!\s*see\b))?\s*(?:[-−+]?\d|\"|true\b|false\b|none\b|on\b|off\b|[a-z]\w*\s+[-−+]?\d)"
)


def stated_defaults(ts_text):
    """Comments of the declarations that state a default value instead of pointing to Rust."""
    out = []
    for c in re.findall(r"/\*.*?\*/", ts_text, re.S):
        m = STATED_DEFAULT.search(c)
        if m:
            out.append(" ".join(c[max(0, m.start() - 30) : m.end() + 20].split()))
    return out


def check(types, ts_text, cross=None):
    interfaces, aliases = ts_declarations(ts_text)
    errors = []
    for c in stated_defaults(ts_text):
        errors.append(f"a comment states a default (write `default: see <RustType>`): …{c}…")
    open_unions = [n for n, a in aliases.items() if re.search(r"\(\s*string\s*&\s*\{\s*\}\s*\)", a)]
    for n in open_unions:
        errors.append(f"{n}: an open union `(string & {{}})` accepts any string and hides a missing name")
    for name, item in sorted(types.items()):
        if name in NOT_DECLARED or (cross is not None and name not in cross):
            continue
        ts = RENAMED.get(name, name)
        where = f"{name} ({item['file']})"
        if resolve(ts, interfaces, aliases, item["kind"] == "struct") is None:
            errors.append(f"{where}: no TypeScript declaration `{ts}` (declare it, or list it in NOT_DECLARED with why)")
            continue
        s = item["serde"]
        if item.get("tuple") or "transparent" in s:
            continue
        if item["kind"] == "struct":
            errors += check_struct(where, ts, item, interfaces, aliases, {i["name"]: i for i in types.values()})
        else:
            errors += check_enum(where, ts, item, interfaces, aliases)
    return errors


def check_struct(where, ts, item, interfaces, aliases, types_by_name):
    errors = []
    members = resolve(ts, interfaces, aliases, True)
    if members is None:
        return [f"{where}: `{ts}` is not an interface"]
    by_name = {m[0]: m for m in members}
    rule = item["serde"].get("rename_all")
    container_default = "default" in item["serde"]
    seen = set()
    for f in item["fields"]:
        a = f["serde"]
        if "skip" in a or ("skip_serializing" in a and "skip_deserializing" in a):
            continue
        if "flatten" in a:
            inner = types_by_name.get(f["type"])
            if inner is None:
                errors.append(f"{where}: cannot follow the flattened field `{f['name']}: {f['type']}`")
                continue
            flat = check_struct(where, ts, dict(item, fields=inner["fields"] + [g for g in item["fields"] if g is not f], serde=dict(item["serde"], **{k: v for k, v in inner["serde"].items() if k == "rename_all"})), interfaces, aliases, types_by_name)
            return flat
        js = a.get("rename") if isinstance(a.get("rename"), str) else rename(f["name"], rule, False)
        seen.add(js)
        if (item["name"], js) in ACCEPTED:
            continue
        if js not in by_name:
            errors.append(f"{where}: field `{js}` is missing from `{ts}`")
            continue
        _, optional, ty = by_name[js]
        is_option = f["type"].startswith("Option<")
        may_be_absent_out = "skip_serializing_if" in a or "skip_serializing" in a
        may_be_absent_in = "default" in a or container_default or is_option
        if may_be_absent_out and not optional:
            errors.append(f"{where}: `{ts}.{js}` may be left out of the output (skip_serializing_if): declare it optional")
        if optional and not (may_be_absent_in or may_be_absent_out):
            errors.append(f"{where}: `{ts}.{js}` is optional in TypeScript but required by serde")
        if is_option and not optional and not re.search(r"\bnull\b", ty):
            errors.append(f"{where}: `{ts}.{js}` is an Option written as null: its type must allow null")
    for k in ("from", "try_from"):
        wire = types_by_name.get(str(item["serde"].get(k, "")).split("::")[-1])
        if wire is not None:
            wrule = wire["serde"].get("rename_all")
            for g in wire["fields"]:
                r = g["serde"].get("rename")
                seen.add(r if isinstance(r, str) else rename(g["name"], wrule, False))
    for m in members:
        if m[0] not in seen:
            errors.append(f"{where}: `{ts}.{m[0]}` has no field in the Rust type")
    return errors


def check_enum(where, ts, item, interfaces, aliases):
    alias = resolve(ts, interfaces, aliases, False)
    if alias is None:
        return [f"{where}: `{ts}` should be a union type"]
    rule = item["serde"].get("rename_all")
    names = set()
    for v in item["variants"]:
        if "skip" in v["serde"] or "other" in v["serde"]:
            continue
        r = v["serde"].get("rename")
        names.add(r if isinstance(r, str) else rename(v["name"], rule, True))
    tag = item["serde"].get("tag")
    if isinstance(tag, str):
        found = set(re.findall(tag + r'\s*:\s*"([^"]*)"', alias))
    elif all(v["unit"] for v in item["variants"]) and "untagged" not in item["serde"]:
        found = top_level_strings(alias)
    else:
        return []
    errors = []
    key = item["name"]
    for n in sorted(names - found):
        if (key, n) in ACCEPTED:
            continue
        errors.append(f"{where}: variant \"{n}\" is missing from `{ts}`")
    for n in sorted(found - names):
        errors.append(f"{where}: `{ts}` has \"{n}\", which is no variant of the Rust type")
    return errors


def ts_text_of(src_dir):
    text = open(os.path.join(src_dir, TS_FILE), encoding="utf-8").read()
    return "\n".join(re.findall(r'r#"(.*?)"#', text, re.S))


def self_test():
    """Plants one drift of each kind in the real declarations and requires each to be found."""
    here = os.path.dirname(os.path.abspath(__file__))
    src = os.path.join(here, "..", "src")
    types, ts = rust_types(src), ts_text_of(src)
    cross = crossing(types, src)
    base = check(types, ts, cross)
    if base:
        print("check_dts self-test: the declarations must pass before drifts are planted:")
        print("\n".join(base))
        return 1
    plants = [
        ("a missing member", lambda t: t.replace("rmsError: number; ", "", 1), "rmsError"),
        ("an extra member", lambda t: t.replace("rmsError: number;", "rmsError: number; rmsErr: number;", 1), "rmsErr"),
        ("a missing enum variant", lambda t: t.replace('| "iterationLimit" | "numericalError"', '| "iterationLimit"', 1), "numericalError"),
        ("an open union", lambda t: t.replace('"alpha2"', '"alpha2" | (string & {})', 1), "open union"),
        ("a wrongly required member", lambda t: t.replace("dwell?: Series", "dwell: Series", 1), "dwell"),
        ("a wrongly optional member", lambda t: t.replace("energy: number; /** [W] */ peakPower", "energy?: number; /** [W] */ peakPower", 1), "energy"),
        ("a null dropped", lambda t: t.replace("minTime: number | null", "minTime: number", 1), "minTime"),
        ("a default stated again", lambda t: t.replace("/** Drop leading and trailing standstill. */", "/** Drop leading and trailing standstill (default false). */", 1), "states a default"),
    ]
    failed = 0
    for what, plant, needle in plants:
        drifted = plant(ts)
        if drifted == ts:
            print(f"check_dts self-test: could not plant {what}")
            failed += 1
            continue
        errs = check(types, drifted, cross)
        if not any(needle in e for e in errs):
            print(f"check_dts self-test: {what} was not found")
            failed += 1
    undeclared = dict(types)
    undeclared["Planted"] = {"name": "Planted", "kind": "struct", "file": "planted.rs", "serde": {}, "fields": [], "variants": []}
    if not any("Planted" in e for e in check(undeclared, ts, cross | {"Planted"})):
        print("check_dts self-test: an undeclared serde type was not found")
        failed += 1
    if failed:
        return 1
    print(f"check_dts self-test: {len(plants) + 1} planted drifts found")
    return 0


def main(argv):
    if argv[1:] == ["--self-test"]:
        return self_test()
    if len(argv) != 2:
        print("usage: check_dts.py SRC_DIR | --self-test", file=sys.stderr)
        return 2
    types = rust_types(argv[1])
    cross = crossing(types, argv[1])
    errors = check(types, ts_text_of(argv[1]), cross)
    for e in errors:
        print(e)
    if errors:
        print(f"check_dts: {len(errors)} mismatches between the Rust serde types and {TS_FILE}")
        return 1
    print(f"check_dts: the {len(cross)} serde types that cross the boundary agree with the TypeScript declarations")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
