#!/usr/bin/python3
"""Checks that semexp's layers go one way (docs/architecture.md).

Algorithm modules (core, world, render, sensor, segmentation, cloud, map, planner, metrics, plot)
include no header of, and link no target of, the file formats, the run database, the stage
runner, the stage bodies, CLI11 or SQLite. Formats (io) and the run database (db) include no
stage runner or stage body, and db nothing but core (no algorithm, format, Eigen or OctoMap);
the stage runner (app) includes no stage body.

  check_layers.py SOURCE_DIR LINKS_DIR   check the tree; LINKS_DIR holds one file per library
                                         target, TARGET.txt, with its direct link libraries
  check_layers.py --self-test SOURCE_DIR LINKS_DIR
                                         copy the tree with one bad include and one bad link
                                         added, and require that each is reported
Prints one line per violation (file:line or target) and exits 1 when there is any.
"""
import os
import re
import shutil
import sys
import tempfile

ALGORITHMS = ["core", "world", "render", "sensor", "segmentation", "cloud", "map", "planner",
              "metrics", "plot"]
ABOVE_ALGORITHMS = ["io", "db", "app", "stages", "report", "audit", "import"]
# module -> the pipeline modules its files must not include
FORBIDDEN_INCLUDES = {m: ABOVE_ALGORITHMS for m in ALGORITHMS}
# The run database depends on core alone: its stores take and return plain structs of their own.
FORBIDDEN_INCLUDES.update({"io": ["db", "app", "stages", "report", "audit", "import"],
                           "db": ["io", "app", "stages", "report", "audit", "import"]
                                 + [m for m in ALGORITHMS if m != "core"],
                           "app": ["stages", "report", "audit", "import"]})
FORBIDDEN_SYSTEM = {m: [r"CLI/", r"sqlite3\.h"] for m in ALGORITHMS}
FORBIDDEN_SYSTEM["io"] = [r"CLI/", r"sqlite3\.h"]
FORBIDDEN_SYSTEM["db"] = [r"CLI/", r"Eigen/", r"octomap/", r"opencv2/"]
# targets of the algorithm modules -> targets they must not reach through links
FORBIDDEN_LINKS = ["semexp_io", "semexp_db", "semexp_app", "semexp_report", "semexp_audit",
                   "semexp_import", "CLI11::CLI11", "SQLite::SQLite3", "sqlite3"]
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def module_of_target(target):
    for m in ALGORITHMS:
        if target in (f"semexp_{m}", f"semexp_{m}_static"):
            return m
    return None


def check_includes(source_dir):
    bad = []
    pipeline = os.path.join(source_dir, "pipeline")
    for module in sorted(os.listdir(pipeline)):
        forbidden = FORBIDDEN_INCLUDES.get(module)
        if forbidden is None:
            continue
        system = [re.compile(p) for p in FORBIDDEN_SYSTEM.get(module, [])]
        for root, _, files in os.walk(os.path.join(pipeline, module)):
            for name in sorted(files):
                if not name.endswith((".h", ".cc")):
                    continue
                path = os.path.join(root, name)
                with open(path, encoding="utf-8") as f:
                    for number, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        header = m.group(2)
                        rel = os.path.relpath(path, source_dir)
                        parts = header.split("/")
                        if len(parts) > 2 and parts[0] == "pipeline" and parts[1] in forbidden:
                            bad.append(f"{rel}:{number}: {module} (an algorithm or lower layer) "
                                       f"includes {header} ({parts[1]} is above it)")
                        elif any(p.match(header) for p in system):
                            bad.append(f"{rel}:{number}: {module} includes <{header}>")
    return bad


def read_links(links_dir):
    links = {}
    for name in os.listdir(links_dir):
        if name.endswith(".txt"):
            with open(os.path.join(links_dir, name), encoding="utf-8") as f:
                text = f.read().strip()
            # Generator expressions the file may keep (e.g. $<LINK_LIBRARY:WHOLE_ARCHIVE,t>).
            items = re.split(r"[;\s]+", text) if text else []
            links[name[:-4]] = [re.sub(r"^\$<LINK_LIBRARY:[A-Z_]+,([^>]+)>$", r"\1", i)
                                for i in items if i]
    return links


def check_links(links_dir):
    links = read_links(links_dir)
    bad = []
    for target in sorted(links):
        module = module_of_target(target)
        if module is None:
            continue
        seen, stack, parent = set(), [target], {target: None}
        while stack:
            t = stack.pop()
            for dep in links.get(t, []):
                if dep in seen:
                    continue
                seen.add(dep)
                parent[dep] = t
                if dep in FORBIDDEN_LINKS or dep.startswith("semexp_stage_"):
                    chain, c = [dep], t
                    while c is not None:
                        chain.append(c)
                        c = parent[c]
                    bad.append(f"target {target} ({module}, an algorithm) links "
                               + " <- ".join(chain))
                else:
                    stack.append(dep)
    return bad


def run(source_dir, links_dir):
    bad = check_includes(source_dir) + check_links(links_dir)
    for line in bad:
        print(line)
    return bad


def self_test(source_dir, links_dir):
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "src")
        shutil.copytree(os.path.join(source_dir, "pipeline"), os.path.join(src, "pipeline"))
        links = shutil.copytree(links_dir, os.path.join(tmp, "links"))
        if run(src, links):
            print("self-test: the unmodified tree already has violations")
            return 1
        with open(os.path.join(src, "pipeline/map/integrator.cc"), "a", encoding="utf-8") as f:
            f.write('\n#include "pipeline/db/database.h"\n')
        with open(os.path.join(links, "semexp_planner.txt"), "a", encoding="utf-8") as f:
            f.write(";semexp_app")
        bad = run(src, links)
        want = ["pipeline/map/integrator.cc", "target semexp_planner"]
        missing = [w for w in want if not any(w in line for line in bad)]
        if missing:
            print("self-test: not reported: " + ", ".join(missing))
            return 1
        print(f"self-test: the bad include and the bad link were reported ({len(bad)} lines)")
        return 0


def main(argv):
    if len(argv) == 4 and argv[1] == "--self-test":
        return self_test(argv[2], argv[3])
    if len(argv) != 3:
        print(__doc__)
        return 2
    bad = run(argv[1], argv[2])
    if bad:
        print(f"layers: {len(bad)} violation(s); see docs/architecture.md")
        return 1
    print("layers: every algorithm module is free of formats, run.db, the stage runner, "
          "CLI11 and SQLite")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
