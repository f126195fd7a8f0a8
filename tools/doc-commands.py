#!/usr/bin/python3
"""Runs the commands of README.md and docs/tutorial.md, so that they stay true (ctest: docs.commands).

usage: /usr/bin/python3 tools/doc-commands.py --build BUILD_DIR [--keep] [FILE.md ...]
(default files: README.md and docs/tutorial.md of the repository this script is in)

The convention, for the documents it checks:
- A fenced block tagged ```sh is run; any other block (```text, ```json, untagged) is not.
  Lines that start with `bash tools/install-deps.sh` are left out: they install packages,
  and CI runs exactly those two lines itself (tools/fresh-root-check.sh).
- The blocks of one document run in order, each as one `bash -e -o pipefail` script, in
  one scratch folder per document: a copy of scenes/, data/ and tools/, and `build` a
  symbolic link to the CMake build folder. So a command reads and writes what it would in
  the repository root after the README's build, and writes nothing into the repository.
- Every command must exit with 0. After each block, the files a command names as its
  output must exist: the value of -o/--output, --display, --sheet, --spectral-exr and
  --diff-image, the second file of `relray display`, and the files of a trailing comment
  `# writes: FILE...`. A name with %04d must match at least one file.
- A ```json block right after a line `<!-- file: PATH -->` must equal the repository's
  file PATH byte for byte (a trailing newline aside): the scene files a tutorial shows are
  the ones it runs.
There is no scaling: the documents' commands are kept small enough to run here as they are
(the tutorial renders at 320x180).
"""
import argparse
import glob
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
OUTPUT_OPTIONS = {"-o", "--output", "--display", "--sheet", "--spectral-exr", "--diff-image"}
FILE_MARK = re.compile(r"^<!--\s*file:\s*(\S+)\s*-->\s*$")


def blocks(path):
    """Yields (line number, tag, text, file mark) for each fenced block of a markdown file."""
    lines = open(path, encoding="utf-8").read().split("\n")
    i = 0
    mark = None
    while i < len(lines):
        m = FILE_MARK.match(lines[i])
        if m:
            mark = m.group(1)
            i += 1
            continue
        if lines[i].startswith("```"):
            tag = lines[i][3:].strip()
            start = i + 1
            j = start
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            if j == len(lines):
                raise SystemExit(f"{path}:{i + 1}: unterminated fenced block")
            yield start, tag, "\n".join(lines[start:j]), mark
            mark = None
            i = j + 1
            continue
        if lines[i].strip():
            mark = None
        i += 1


def commands(text):
    """The block's commands, continuation lines joined, install-deps lines left out."""
    out = []
    cur = ""
    for line in text.split("\n"):
        if cur:
            cur += "\n" + line
        else:
            cur = line
        if line.endswith("\\"):
            continue
        if cur.strip() and not cur.lstrip().startswith("#") and not cur.startswith("bash tools/install-deps.sh"):
            out.append(cur)
        cur = ""
    return out


def outputs(cmd):
    """The files a command says it writes."""
    files = []
    code, _, comment = cmd.partition(" # ")
    m = re.match(r"\s*writes:\s*(.*)", comment)
    if m:
        files += m.group(1).split()
    for part in re.split(r"&&|\|", code):
        try:
            words = shlex.split(part)
        except ValueError:
            continue
        for k, w in enumerate(words[:-1]):
            if w in OUTPUT_OPTIONS:
                files.append(words[k + 1])
        if len(words) >= 4 and words[0].endswith("relray") and words[1] == "display":
            files.append(words[3])
    return files


def exists(scratch, name):
    if "%04d" in name:
        return bool(glob.glob(os.path.join(scratch, name.replace("%04d", "[0-9][0-9][0-9][0-9]"))))
    return os.path.isfile(os.path.join(scratch, name))


def check(doc, build, keep):
    failures = []
    scratch = tempfile.mkdtemp(prefix="relray-doc-")
    try:
        for d in ("scenes", "data", "tools"):
            shutil.copytree(os.path.join(ROOT, d), os.path.join(scratch, d), symlinks=True)
        os.symlink(build, os.path.join(scratch, "build"))
        rel = os.path.relpath(doc, ROOT)
        n_run = n_files = 0
        for line, tag, text, mark in blocks(doc):
            where = f"{rel}:{line}"
            if mark:
                n_files += 1
                try:
                    want = open(os.path.join(ROOT, mark), encoding="utf-8").read()
                except OSError as e:
                    failures.append(f"{where}: the block is marked as {mark}, which cannot be read ({e.strerror})")
                    continue
                if want.rstrip("\n") != text.rstrip("\n"):
                    failures.append(f"{where}: the block shown is not the file {mark} (update one of them)")
            if tag != "sh":
                continue
            cmds = commands(text)
            if not cmds:
                continue
            n_run += 1
            t0 = time.monotonic()
            p = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", "\n".join(cmds)], cwd=scratch,
                               capture_output=True, text=True, timeout=600)
            dt = time.monotonic() - t0
            print(f"{where}: {len(cmds)} command(s), exit {p.returncode}, {dt:.1f} s")
            if p.returncode != 0:
                tail = "\n".join((p.stdout + p.stderr).strip().split("\n")[-8:])
                failures.append(f"{where}: exit {p.returncode}:\n  " + "\n  ".join(cmds) + "\n  output (last lines):\n    "
                                + tail.replace("\n", "\n    "))
                continue
            for c in cmds:
                for f in outputs(c):
                    if not exists(scratch, f):
                        failures.append(f"{where}: `{c.splitlines()[0]}` says it writes {f}, which does not exist")
        print(f"{rel}: {n_run} block(s) run, {n_files} file(s) compared, in {scratch}")
    finally:
        if keep:
            print(f"kept {scratch}")
        else:
            shutil.rmtree(scratch, ignore_errors=True)
    return failures


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", required=True, help="the CMake build folder (with relray in it)")
    ap.add_argument("--keep", action="store_true", help="keep the scratch folders")
    ap.add_argument("files", nargs="*", default=[os.path.join(ROOT, "README.md"), os.path.join(ROOT, "docs", "tutorial.md")])
    a = ap.parse_args()
    build = os.path.abspath(a.build)
    if not os.path.isfile(os.path.join(build, "relray")):
        raise SystemExit(f"doc-commands: error: {build}/relray does not exist (build it first)")
    failures = []
    for f in a.files:
        failures += check(os.path.abspath(f), build, a.keep)
    for f in failures:
        print("FAILED " + f, file=sys.stderr)
    if failures:
        sys.exit(1)
    print("all documented commands ran and wrote their files")


if __name__ == "__main__":
    main()
