#!/usr/bin/env bash
# scripts/check-links.sh: every relative link and #anchor of README.md and of the user
# guide (the mdBook whose source is docs/, docs/SUMMARY.md) points at something that
# exists. Checked, outside code blocks and code spans:
#   - [text](path), ![alt](path), [text](path#anchor), [text](#anchor): the file exists
#     (relative to the linking file), and the anchor is a heading id of the target
#     (mdBook's and GitHub's rule: lower case, letters, digits, `-` and `_` kept, spaces
#     to `-`, the rest dropped, a repeated id numbered -1, -2, ...);
#   - a link from a page of the book stays inside docs/ (else it breaks in the built
#     book); README.md may link anywhere in the repository;
#   - every chapter of docs/SUMMARY.md exists;
#   - {{#include FILE}} and {{#include FILE:NAME}}: FILE exists and holds the
#     ANCHOR: NAME ... ANCHOR_END: NAME pair.
# Web links (http:, https:, mailto:) are not fetched. Exit 0 when all hold, else 1 with
# one line per broken link: FILE:LINE: the link and why.
set -euo pipefail
cd "$(dirname "$0")/.."
exec python3 - "$@" <<'PY'
import os
import re
import sys
import unicodedata

ROOT = os.getcwd()
BOOK = os.path.join(ROOT, "docs")
LINK = re.compile(r"!?\[(?:[^\]\\]|\\.)*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
INCLUDE = re.compile(r"\{\{#include\s+([^}\s]+)\s*\}\}")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")


def strip_code(lines):
    """The lines with fenced code blocks blanked and code spans removed."""
    out, fence = [], None
    for line in lines:
        s = line.lstrip()
        m = re.match(r"(```+|~~~+)", s)
        if fence is None and m:
            fence = m.group(1)[0] * 3
            out.append("")
            continue
        if fence is not None:
            if s.startswith(fence):
                fence = None
            out.append("")
            continue
        out.append(re.sub(r"(`+)(?:(?!\1).)+?\1", "", line))
    return out


def slug(text):
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)  # a link's text only
    text = re.sub(r"<[^>]+>", "", text)
    text = text.replace("`", "").replace("*", "")
    out = []
    for ch in text.strip().lower():
        if ch.isalnum() or ch in "-_":
            out.append(ch)
        elif ch.isspace():
            out.append("-")
        elif unicodedata.category(ch).startswith("M"):
            out.append(ch)
    return "".join(out)


_ids = {}


def anchors(path):
    """The heading ids of a Markdown file."""
    if path not in _ids:
        seen, ids = {}, set()
        with open(path, encoding="utf-8") as f:
            lines = f.read().split("\n")
        for line in strip_code(lines):
            m = HEADING.match(line)
            if not m:
                continue
            base = slug(m.group(2))
            n = seen.get(base, 0)
            ids.add(base if n == 0 else f"{base}-{n}")
            seen[base] = n + 1
        for m in re.finditer(r"<a\s+(?:name|id)=\"([^\"]+)\"", "\n".join(lines)):
            ids.add(m.group(1))
        _ids[path] = ids
    return _ids[path]


errors = []


def check_file(path):
    rel = os.path.relpath(path, ROOT)
    in_book = os.path.commonpath([path, BOOK]) == BOOK
    with open(path, encoding="utf-8") as f:
        raw = f.read().split("\n")
    for no, (line, plain) in enumerate(zip(raw, strip_code(raw)), 1):
        for m in INCLUDE.finditer(line):
            target, _, name = m.group(1).partition(":")
            full = os.path.normpath(os.path.join(os.path.dirname(path), target))
            if not os.path.isfile(full):
                errors.append(f"{rel}:{no}: {{{{#include {m.group(1)}}}}}: no file {os.path.relpath(full, ROOT)}")
            elif name and not re.search(r"ANCHOR:\s*" + re.escape(name) + r"\b", open(full, encoding="utf-8").read()):
                errors.append(f"{rel}:{no}: {{{{#include {m.group(1)}}}}}: no ANCHOR: {name} in {target}")
        for m in LINK.finditer(plain):
            target = m.group(1)
            if re.match(r"[a-z][a-z0-9+.-]*:", target, re.I):
                continue  # a web link or mailto:
            file_part, _, frag = target.partition("#")
            full = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) if file_part else path
            shown = f"{rel}:{no}: ({target})"
            if not os.path.exists(full):
                errors.append(f"{shown}: no such file {os.path.relpath(full, ROOT)}")
                continue
            if in_book and os.path.commonpath([full, BOOK]) != BOOK:
                errors.append(f"{shown}: outside docs/, so broken in the built book")
                continue
            if frag:
                if not full.endswith(".md"):
                    errors.append(f"{shown}: an anchor on a file that is not Markdown")
                elif frag not in anchors(full):
                    errors.append(f"{shown}: no heading #{frag} in {os.path.relpath(full, ROOT)}")


files = [os.path.join(ROOT, "README.md")]
for d, _, names in os.walk(BOOK):
    files += [os.path.join(d, n) for n in sorted(names) if n.endswith(".md")]
for p in files:
    check_file(p)

summary = os.path.join(BOOK, "SUMMARY.md")
chapters = 0
with open(summary, encoding="utf-8") as f:
    for no, line in enumerate(f, 1):
        for m in LINK.finditer(line):
            chapters += 1
            if not os.path.isfile(os.path.join(BOOK, m.group(1))):
                errors.append(f"docs/SUMMARY.md:{no}: chapter {m.group(1)} does not exist")

for e in errors:
    print(e)
print(f"check-links: {len(files)} files, {chapters} chapters, {len(errors)} broken", file=sys.stderr)
sys.exit(1 if errors else 0)
PY
