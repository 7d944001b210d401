#!/usr/bin/env python3
"""The codebase's shape (docs/design.md), checked by scripts/test.sh:
- no import cycle between the modules (files) of any crate under crates/, nested modules
  included: an edge A -> B when A's source names `crate::B...`, `super::...` or `self::...`
  (a `use` or a path in code; unit tests excluded); declaring `mod b;` is not an edge;
- no Rust source file over MAX_LINES lines.
Prints every problem found and exits 1 if there is any. An argument replaces crates/."""
import pathlib, re, sys

root = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent / "crates"


def module_of(src: pathlib.Path, path: pathlib.Path) -> tuple:
    parts = list(path.relative_to(src).with_suffix("").parts)
    if parts[-1] in ("lib", "main", "mod"):
        parts = parts[:-1]
    return tuple(parts)


def strip(text: str) -> str:
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r'"(\\.|[^"\\])*"', '""', text)
    # unit tests may reach back into their parent: not part of the module graph
    return re.split(r"#\[cfg\(test\)\]\s*mod tests", text)[0]


def cycles_of(src: pathlib.Path) -> list:
    modules = {module_of(src, p): p for p in src.rglob("*.rs")}
    edges = {m: set() for m in modules}

    def resolve(path: tuple) -> tuple:
        # the longest prefix that is a module
        for k in range(len(path), -1, -1):
            if path[:k] in modules:
                return path[:k]
        return ()

    for m, p in modules.items():
        text = strip(p.read_text())
        is_dir_module = p.stem in ("mod", "lib", "main")
        here = m if is_dir_module else m
        for match in re.finditer(r"\b(crate|super|self)((?:::\w+)+|::\{)", text):
            head, rest = match.group(1), match.group(2)
            names = tuple(x for x in rest.split("::") if x and x != "{")
            if head == "crate":
                base = ()
            elif head == "super":
                base = m[:-1]
            else:
                base = m
            # `use super::{a, b}` / `use crate::x::{a, b}`: each name inside the braces
            tail = text[match.end():match.end() + 400]
            if rest.endswith("{") or tail.startswith("::{") or tail.startswith("{"):
                inner = tail[tail.index("{") + 1:]
                depth, body = 1, ""
                for ch in inner:
                    depth += ch == "{"
                    depth -= ch == "}"
                    if depth == 0:
                        break
                    body += ch
                targets = [base + names + tuple(x.strip().split("::")[0:1]) for x in body.split(",") if x.strip()]
            else:
                targets = [base + names]
            for t in targets:
                target = resolve(t)
                if target != m and not (target == m[: len(target)] and head == "self"):
                    edges[m].add(target)
    # Tarjan's strongly connected components
    index, low, stack, on, out, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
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
                out.append(comp)

    sys.setrecursionlimit(10000)
    for v in modules:
        if v not in index:
            visit(v)
    return out


MAX_LINES = 800

found = False
for path in sorted(root.glob("*/**/*.rs")):
    if "target" in path.parts or "fuzz" in path.parts:
        continue
    lines = path.read_text().count("\n")
    if lines > MAX_LINES:
        found = True
        print(f"{path.relative_to(root)}: {lines} lines, above {MAX_LINES}")
for src in sorted(root.glob("*/src")):
    for comp in cycles_of(src):
        found = True
        names = ", ".join("::".join(("crate",) + c) for c in sorted(comp))
        print(f"{src.parent.name}: import cycle among {names}")
sys.exit(1 if found else 0)
