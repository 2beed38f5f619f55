#!/usr/bin/env python3
"""The README's figures: doc/figures.yaml, and the README tables made from it.

  figures.py aggregate OUT.yaml SEEDS_TEXT MEASURED...   min / max per figure over the
                                                         measured files ("key value" lines,
                                                         one file per seed) -> OUT.yaml
  figures.py update OUT.yaml MEASURED...                 the same for the figures measured;
                                                         OUT.yaml's other figures are kept
                                                         (scripts/benchmark --only)
  figures.py render DOC... FIGURES.yaml                  rewrites the figure blocks of each DOC
                                                         (README.md, doc/sweeps.md)
  figures.py check DOC... FIGURES.yaml                   exit 1 (with a diff) when they differ

A figure block is the text between "<!-- figures:NAME -->" (or
"<!-- figures:NAME SCOPE -->") and "<!-- /figures -->"; it is made by
scripts/lib/figure_blocks/NAME.py (its render(figs, meta), or
render(figs, meta, scope=SCOPE)) from doc/figures.yaml and never edited by hand.
The README's blocks hold the rows every CI run checks against the code; the
rows only a benchmark sweep checks (scope "sweep") are in doc/sweeps.md. scripts/benchmark runs the measurements and then
`render`; `readme_figures_test` (ctest) runs `check`; the end-to-end tests
(libvisualloc/src/testing/figures.h) check each figure against the code.
doc/figures.yaml is read and written here line by line (no YAML library
needed): `  key: {min: A, max: B}` under `figures:`.
"""
import difflib
import importlib.util
import inspect
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
BLOCKS_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "figure_blocks")

BEGIN = re.compile(r"<!-- figures:([a-z_]+)(?: ([a-z_]+))? -->")
END = "<!-- /figures -->"
SCOPES = ("sweep",)  # a block's rows: none (README: what every CI run checks), or "sweep" (doc/sweeps.md)


def read_figures(path):
    figures, meta = {}, {}
    line_re = re.compile(r"^  ([A-Za-z0-9_.]+): \{min: ([^,]+), max: ([^}]+)\}$")
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.rstrip("\n")
            if not line or line.startswith("#") or line == "figures:":
                continue
            m = line_re.match(line)
            if m:
                figures[m.group(1)] = (float(m.group(2)), float(m.group(3)))
            elif re.match(r"^[a-z_]+: ", line):
                k, v = line.split(": ", 1)
                meta[k] = v
            else:
                sys.exit(f"{path}:{n}: not a figure line: {line!r}")
    return figures, meta


def aggregate(out_path, seeds, measured_paths, keep=None):
    """keep: figures (key -> (min, max)) not measured now that stay as they were."""
    values = {}
    for p in measured_paths:
        with open(p) as f:
            for n, line in enumerate(f, 1):
                parts = line.split()
                if len(parts) != 2:
                    sys.exit(f"{p}:{n}: expected 'key value', got {line!r}")
                values.setdefault(parts[0], []).append(float(parts[1]))
    with open(out_path, "w") as f:
        f.write("# The README's figures, made by scripts/benchmark: do not edit by hand.\n"
                "# Per figure the smallest and the largest value over the seeds below; the README\n"
                "# tables are rendered from this file (scripts/lib/figures.py) and the tests\n"
                "# check the code against it (libvisualloc/src/testing/figures.h).\n")
        f.write(f"seeds: {seeds}\n")
        f.write("figures:\n")
        for k in sorted(set(values) | set(keep or {})):
            v = values[k] if k in values else keep[k]
            f.write(f"  {k}: {{min: {min(v):.6g}, max: {max(v):.6g}}}\n")


def load_block(name, doc_path):
    """The renderer of block NAME: scripts/lib/figure_blocks/NAME.py's render(figs, meta)."""
    path = os.path.join(BLOCKS_DIR, name + ".py")
    if not os.path.isfile(path):
        known = sorted(f[:-3] for f in os.listdir(BLOCKS_DIR) if f.endswith(".py"))
        sys.exit(f"{doc_path}: unknown figure block {name} (known: {', '.join(known)}; one file each in {BLOCKS_DIR})")
    spec = importlib.util.spec_from_file_location("figure_block_" + name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.render


def render_text(readme, figures, meta, doc_path):
    out, pos = [], 0
    for m in BEGIN.finditer(readme):
        if m.start() < pos:
            continue
        end = readme.find(END, m.end())
        if end < 0:
            sys.exit(f"{doc_path}: {m.group(0)} has no {END}")
        out.append(readme[pos:m.end()])
        if m.group(2) and m.group(2) not in SCOPES:
            sys.exit(f"{doc_path}: {m.group(0)}: unknown scope {m.group(2)} (known: {', '.join(SCOPES)})")
        render = load_block(m.group(1), doc_path)
        if m.group(2) and "scope" not in inspect.signature(render).parameters:
            sys.exit(f"{doc_path}: {m.group(0)}: block {m.group(1)} has no scopes")
        out.append("\n" + (render(figures, meta, scope=m.group(2)) if m.group(2) else render(figures, meta)) + "\n")
        pos = end
    out.append(readme[pos:])
    return "".join(out)


def main(argv):
    if len(argv) >= 3 and argv[1] == "aggregate":
        aggregate(argv[2], argv[3], argv[4:])
        return 0
    if len(argv) >= 3 and argv[1] == "update":
        old, meta = read_figures(argv[2])
        aggregate(argv[2], meta.get("seeds", "?"), argv[3:], keep=old)
        return 0
    if len(argv) >= 4 and argv[1] in ("render", "check"):
        doc_paths, figures_path = argv[2:-1], argv[-1]
        figures, meta = read_figures(figures_path)
        stale = False
        for doc_path in doc_paths:
            with open(doc_path) as f:
                doc = f.read()
            try:
                new = render_text(doc, figures, meta, doc_path)
            except KeyError as e:
                print(f"{doc_path}: {e.args[0]}", file=sys.stderr)
                return 1
            if argv[1] == "render":
                with open(doc_path, "w") as f:
                    f.write(new)
            elif new != doc:
                sys.stdout.writelines(difflib.unified_diff(doc.splitlines(True), new.splitlines(True),
                                                           doc_path, "rendered from " + figures_path))
                print(f"{doc_path}: its figure tables differ from {figures_path}: "
                      "run scripts/benchmark (or scripts/lib/figures.py render)", file=sys.stderr)
                stale = True
            else:
                print(f"{doc_path}: figure tables match {figures_path}")
        return 1 if stale else 0
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
