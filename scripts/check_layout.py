#!/usr/bin/env python3
"""The workspace's layout rules, checked (run by `cargo xtask test`):

1. No import circle between the top-level modules of a crate. Every `src/**/*.rs` maps to its
   top-level module (`src/a.rs` and `src/a/**` are module `a`); the `crate::b` paths it names
   outside comments (tests included) are its edges; every strongly connected group of more
   than one module is printed.
2. No Rust source file over 400 lines unless its `//!` doc gives the reason, on a line
   starting `//! Over 400 lines:`.

Exit status 1 when a rule is broken. Usage: scripts/check_layout.py [crate-dir …] (default:
every crate of the workspace).
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent


def crates():
    for cargo in sorted(ROOT.glob("**/Cargo.toml")):
        if "target" in cargo.parts or cargo.parent == ROOT:
            continue
        if (cargo.parent / "src").is_dir():
            yield cargo.parent


def graph(crate):
    src = crate / "src"
    edges = {}
    for f in src.rglob("*.rs"):
        rel = f.relative_to(src).parts
        top = rel[0][:-3] if len(rel) == 1 else rel[0]
        if top in ("lib", "main"):
            continue
        # Paths in comments (doc links) are not imports.
        text = "\n".join(line.split("//")[0] for line in f.read_text().splitlines())
        names = set(re.findall(r"\bcrate::([a-z_][a-z0-9_]*)", text))
        edges.setdefault(top, set()).update(n for n in names if n != top)
    return edges


def cycles(edges):
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in edges:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                out.append(sorted(group))

    for v in list(edges):
        if v not in index:
            visit(v)
    return out


MAX_LINES = 400
REASON = "//! Over 400 lines:"


def long_files(crate):
    for f in sorted(crate.rglob("*.rs")):
        if "target" in f.relative_to(crate).parts:
            continue
        lines = f.read_text().splitlines()
        if len(lines) > MAX_LINES and not any(line.startswith(REASON) for line in lines):
            yield f, len(lines)


found = False
for crate in [pathlib.Path(p).resolve() for p in sys.argv[1:]] or list(crates()):
    for group in cycles(graph(crate)):
        found = True
        print(f"import circle in {crate.relative_to(ROOT)}: {' <-> '.join(group)}")
    for f, n in long_files(crate):
        found = True
        print(f"{f.relative_to(ROOT)}: {n} lines, over {MAX_LINES}, and its //! doc gives no reason ('{REASON} …')")
sys.exit(1 if found else 0)
