#!/usr/bin/env bash
# scripts/module-cycles.sh [--edges] [--fail] [CRATE_DIR...]: the dependency cycles
# between sibling modules of each crate (default: every crates/*).
#
# A module's file is found as rustc finds it (src/a.rs or src/a/mod.rs is `a`,
# src/a/b.rs is `a::b`; lib.rs and main.rs are the root). A file refers to a module by a
# path `crate::…`, `super::…` or `self::…`, in a `use` (brace groups expanded) or in an
# expression, outside comments, strings and inline modules (`mod m { … }`, where `super`
# is resolved from `m`); test code (files `tests.rs`, inline `mod tests`) is left out.
# For every module P and two of its children X ≠ Y, X → Y when code inside X (its file
# or any module below it) names P::Y or something below it. A cycle is a strongly
# connected set of two or more children of one parent (Tarjan's algorithm): the modules
# of such a set cannot be understood, tested or moved apart one by one.
#
# Prints each cycle as `crate: parent: a -> b -> … (edges: a->b [file:line], …)`; with
# --edges also every edge. Exit 0, or 1 with --fail when a cycle exists.
set -euo pipefail
cd "$(dirname "$0")/.."
exec python3 - "$@" <<'PY'
import os
import re
import sys

args = sys.argv[1:]
show_edges = "--edges" in args
fail = "--fail" in args
crates = [a for a in args if not a.startswith("--")] or sorted(
    os.path.join("crates", c) for c in os.listdir("crates") if os.path.isdir(os.path.join("crates", c, "src")))


def strip_comments(text):
    """The source with comments blanked (line numbers kept) and string contents dropped."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            depth, i = 1, i + 2
            while i < n and depth:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    if text[i] == "\n":
                        out.append("\n")
                    i += 1
        elif c == '"' or (c == "r" and re.match(r'r#*"', text[i:i + 8]) and not (i and (text[i - 1].isalnum() or text[i - 1] == "_"))):
            m = re.match(r'r(#*)"', text[i:i + 8])
            end = '"' + m.group(1) if m else '"'
            i += len(m.group(0)) if m else 1
            while i < n and not text.startswith(end, i):
                if text[i] == "\\" and not m:
                    i += 1
                elif text[i] == "\n":
                    out.append("\n")
                i += 1
            i += len(end)
            out.append('""')
        elif c == "'" and re.match(r"'(\\.|[^\\'])'", text[i:i + 4]):
            i += len(re.match(r"'(\\.|[^\\'])'", text[i:i + 4]).group(0))
        else:
            out.append(c)
            i += 1
    return "".join(out)


def expand(tree):
    """The paths of a use tree: `a::{b, c::{d, e}}` → a::b, a::c::d, a::c::e."""
    tree = re.sub(r"\s+", "", tree)
    m = re.match(r"^(.*?)\{(.*)\}$", tree)
    if not m:
        return [re.sub(r"as\w+$", "", tree)] if tree else []
    prefix, inner = m.group(1), m.group(2)
    parts, depth, cur = [], 0, ""
    for ch in inner:
        if ch == "," and depth == 0:
            parts.append(cur)
            cur = ""
            continue
        depth += ch == "{"
        depth -= ch == "}"
        cur += ch
    parts.append(cur)
    return [prefix + q for p in parts if p for q in expand(p)]


def module_of(src, path):
    rel = os.path.relpath(path, src)[:-3].split(os.sep)
    if rel[-1] in ("lib", "main", "mod"):
        rel = rel[:-1]
    return tuple(rel)


def inline_modules(text):
    """(start, end, name) of each inline `mod name { ... }` of a file's stripped text."""
    spans, stack, depth = [], [], 0
    for m in re.finditer(r"\bmod\s+(\w+)\s*\{|[{}]", text):
        if m.group(1):
            stack.append((m.end(), depth, m.group(1)))
            depth += 1
        elif m.group(0) == "{":
            depth += 1
        else:
            depth -= 1
            if stack and stack[-1][1] == depth:
                s, _, name = stack.pop()
                spans.append((s, m.start(), name))
    return spans


def resolve(path, module, is_mod_rs):
    """A `crate::`/`super::`/`self::` path as absolute module segments, else None."""
    segs = [s for s in path.split("::") if s]
    if not segs:
        return None
    if segs[0] == "crate":
        return tuple(segs[1:])
    if segs[0] in ("self", "super"):
        base = list(module)
        while segs and segs[0] in ("self", "super"):
            if segs.pop(0) == "super":
                base = base[:-1]
        return tuple(base + segs)
    return None


any_cycle = False
for crate in crates:
    src = os.path.join(crate, "src")
    edges = {}  # (parent, x, y) -> first "file:line"
    modules = {module_of(src, os.path.join(d, n)) for d, _, ns in os.walk(src) for n in ns if n.endswith(".rs")}
    for d, _, names in os.walk(src):
        for name in sorted(names):
            if not name.endswith(".rs") or name == "tests.rs":
                continue
            path = os.path.join(d, name)
            module = module_of(src, path)
            text = strip_comments(open(path, encoding="utf-8").read())
            spans = inline_modules(text)
            refs = []
            for m in re.finditer(r"\buse\s+([^;]+);", text):
                refs += [(p, m.start()) for p in expand(m.group(1))]
            for m in re.finditer(r"(?<![\w:])((?:crate|super|self)(?:::\w+)+)", text):
                refs.append((m.group(1), m.start()))
            for p, at in refs:
                line = text.count("\n", 0, at) + 1
                here = module + tuple(n for s, e, n in spans if s <= at < e)
                if "tests" in here[len(module):]:
                    continue  # an inline `mod tests`: test code, as tests.rs files
                target = resolve(p, here, name == "mod.rs")
                if not target:
                    continue
                module_here = module
                # the deepest common parent of the referring module and the target
                k = 0
                while k < len(module_here) and k < len(target) and module_here[k] == target[k]:
                    k += 1
                if k >= len(module_here) or k >= len(target):
                    continue  # a reference to an ancestor or into itself
                if target[: k + 1] not in modules:
                    continue  # an item of the parent (a function, a type), not a module
                key = (target[:k], module_here[k], target[k])
                edges.setdefault(key, f"{os.path.relpath(path, crate)}:{line}")
    children = {}
    for (parent, x, y), where in sorted(edges.items()):
        children.setdefault(parent, {}).setdefault(x, []).append((y, where))
        if show_edges:
            print(f"{os.path.basename(crate)}: {'::'.join(parent) or 'crate'}: {x} -> {y} [{where}]")
    for parent, graph in sorted(children.items()):
        index, low, stack, on, sccs, counter = {}, {}, [], set(), [], [0]

        def visit(v):
            index[v] = low[v] = counter[0]
            counter[0] += 1
            stack.append(v)
            on.add(v)
            for w, _ in graph.get(v, []):
                if w not in index:
                    visit(w)
                    low[v] = min(low[v], low[w])
                elif w in on:
                    low[v] = min(low[v], index[w])
            if low[v] == index[v]:
                comp = []
                while True:
                    w = stack.pop()
                    on.discard(w)
                    comp.append(w)
                    if w == v:
                        break
                if len(comp) > 1:
                    sccs.append(sorted(comp))

        for v in sorted(graph):
            if v not in index:
                visit(v)
        for comp in sccs:
            any_cycle = True
            inside = [f"{x}->{y} [{w}]" for x in comp for y, w in graph.get(x, []) if y in comp]
            print(f"{os.path.basename(crate)}: {'::'.join(parent) or 'crate'}: {' <-> '.join(comp)} (edges: {', '.join(inside)})")
if not any_cycle:
    print("module-cycles: no cycle", file=sys.stderr)
sys.exit(1 if fail and any_cycle else 0)
PY
