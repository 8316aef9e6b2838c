#!/usr/bin/env python3
"""Runs the command blocks of a Markdown file the way a reader would, and
checks that each command exits as the document says (docs/developing.md,
"Docs that run").

A fenced block marked `sh` holds commands, one per line (a trailing `\\`
continues it); every other block says what it is (`json`, `text`, ...), and a
block with no language at all is an error, so no command hides from the test.
Commands run in order, from a copy of the repository's configs/, scripts/
and docs/ with build/ and ../shared linked in (outputs stay in the copy),
with the local walls' head ports moved to free ones. A comment on a command
may hold one directive, read by people and by this test:

    [ci: exit 0|3]          the exit codes the doc promises (default 0)
    [ci: runs COMMAND]      the small-scale variant CI runs instead (stated
                            next to the full one: the doc says what CI checks)
    [ci: adds ARGS]         CI appends ARGS (e.g. --frames 3 for a window)
    [ci: xvfb]              under xvfb-run (a window on a virtual display)
    [ci: timeout S]         seconds allowed (default 300)
    [ci: in the checkout]   from the repository itself (scripts/demo.sh)
    [ci: is the CI]         not run here: .ci/run runs it (scripts/test.sh)

Clauses combine with ';'. Every daemon a `launch-wall.sh WALL start` started
is stopped at the end, whatever happened.

    run_doc_commands.py --doc README.md --source ROOT --build BUILD [--list]
"""
import argparse
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

DIRECTIVE = re.compile(r"\[ci:\s*([^\]]*)\]")


class DocError(Exception):
    pass


def comment_start(line):
    """Index of the '#' that starts the line's shell comment, or -1."""
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (i == 0 or line[i - 1].isspace()):
            return i
    return -1


def blocks(path):
    """(language, first line number, lines) of every fenced block."""
    out, lang, start, body = [], None, 0, None
    for number, line in enumerate(open(path, encoding="utf-8").read().split("\n"), 1):
        if line.startswith("```"):
            if body is None:
                lang, start, body = line[3:].strip(), number, []
            else:
                out.append((lang, start, body))
                body = None
        elif body is not None:
            body.append((number, line))
    if body is not None:
        raise DocError(f"{path}:{start}: a fenced block that never ends")
    return out


def parse_directive(text, where):
    d = {"exit": {0}, "timeout": 300}
    for clause in (c.strip() for c in text.split(";")):
        if not clause:
            continue
        if m := re.fullmatch(r"exit ([0-9|]+)", clause):
            d["exit"] = {int(x) for x in m.group(1).split("|")}
        elif clause.startswith("runs "):
            d["runs"] = clause[5:].strip()
        elif clause.startswith("adds "):
            d["adds"] = clause[5:].strip()
        elif m := re.fullmatch(r"timeout (\d+)", clause):
            d["timeout"] = int(m.group(1))
        elif clause in ("xvfb", "in the checkout", "is the CI"):
            d[clause] = True
        else:
            raise DocError(f"{where}: unknown [ci: ...] clause '{clause}'")
    return d


def commands(path):
    found = []
    for lang, start, body in blocks(path):
        if lang == "":
            raise DocError(f"{path}:{start}: a fenced block without a language: mark it sh (commands), "
                           "json or text")
        if lang.split()[0] != "sh":
            continue
        pending, first = "", None
        for number, line in body:
            if first is None:
                first = number
            pending += line
            if pending.endswith("\\"):
                pending = pending[:-1]
                continue
            text, comment = pending, ""
            cut = comment_start(text)
            if cut >= 0:
                text, comment = text[:cut], text[cut + 1:]
            text = " ".join(text.split())
            where = f"{path}:{first}"
            if text:
                m = DIRECTIVE.search(comment)
                directive = parse_directive(m.group(1), where) if m else parse_directive("", where)
                if "..." in text and "runs" not in directive:
                    raise DocError(f"{where}: '...' in a command: write it whole, or give the [ci: runs ...] variant")
                found.append({"where": where, "command": text, **directive})
            pending, first = "", None
    return found


def free_ports(source, n):
    out = subprocess.run([sys.executable, os.path.join(source, "tests/support/free_ports.py"), str(n)],
                         check=True, capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def make_sandbox(source, build, work):
    main = os.path.join(work, "main")
    os.makedirs(main)
    for d in ("configs", "scripts", "docs"):
        shutil.copytree(os.path.join(source, d), os.path.join(main, d), symlinks=True)
    os.symlink(os.path.abspath(build), os.path.join(main, "build"))
    shared = os.path.join(source, "..", "shared")
    if os.path.isdir(shared):
        os.symlink(os.path.realpath(shared), os.path.join(work, "shared"))
    # Local walls get head ports nobody else holds (tests run in parallel,
    # a reader's own demo may hold the shipped ones).
    for name in sorted(os.listdir(os.path.join(main, "configs"))):
        path = os.path.join(main, "configs", name)
        try:
            wall = json.load(open(path))
        except (OSError, ValueError):
            continue
        head = wall.get("head") if isinstance(wall, dict) else None
        if isinstance(head, dict) and head.get("host") == "127.0.0.1" and "event_port" in head:
            head["event_port"], head["record_port"] = free_ports(source, 2)
            json.dump(wall, open(path, "w"), indent=1)
    return main


def run(cmd, env, cwd, log, source):
    if cmd.get("is the CI"):
        # .ci/run, and the README's test command it runs, which builds.
        ci = "".join(open(os.path.join(source, f)).read() for f in (".ci/run", "scripts/test.sh"))
        name = cmd["command"].split()[0]
        if name not in ci and os.path.basename(name) not in ci:
            return False, f"neither .ci/run nor scripts/test.sh runs '{name}'"
        return True, "run by .ci/run"
    text = cmd.get("runs", cmd["command"])
    if "adds" in cmd:
        text += " " + cmd["adds"]
    argv = ["bash", "-c", "set -o pipefail; " + text]
    if cmd.get("xvfb"):
        argv = ["xvfb-run", "-a", "-s", "-screen 0 1600x900x24"] + argv
    started = time.monotonic()
    with open(log, "w") as out:
        out.write(f"$ {text}\n")
        out.flush()
        try:
            rc = subprocess.run(argv, cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT,
                                timeout=cmd["timeout"], start_new_session=True).returncode
        except subprocess.TimeoutExpired:
            return False, f"still running after {cmd['timeout']} s"
    seconds = time.monotonic() - started
    if rc not in cmd["exit"]:
        return False, f"exit {rc}, the doc says {'|'.join(map(str, sorted(cmd['exit'])))} ({seconds:.0f} s)"
    return True, f"exit {rc} ({seconds:.0f} s)"


def stop_walls(started, env, cwd):
    for wall in started:
        subprocess.run(["scripts/launch-wall.sh", wall, "stop"], cwd=cwd, env=env,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=60)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--doc", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("--build", required=True)
    p.add_argument("--list", action="store_true", help="only parse and list the commands")
    a = p.parse_args()
    doc = os.path.relpath(os.path.join(a.source, a.doc), a.source)
    try:
        cmds = commands(os.path.join(a.source, a.doc))
    except (DocError, OSError) as e:
        print(f"docs: {e}", file=sys.stderr)
        return 1
    if a.list:
        for c in cmds:
            print(f"{c['where']}: {c.get('runs', c['command'])}")
        print(f"docs: {doc}: {len(cmds)} commands")
        return 0
    if not cmds:
        print(f"docs: {doc}: no command blocks; every block says what it holds")
        return 0
    work = tempfile.mkdtemp(prefix="voltune-docs.")
    main_dir = make_sandbox(a.source, a.build, work)
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    env.update(XDG_RUNTIME_DIR=os.path.join(work, "run"), XDG_CACHE_HOME=os.path.join(work, "cache"),
               VOLTUNE_BUILD_DIR=os.path.abspath(a.build))
    os.makedirs(env["XDG_RUNTIME_DIR"], mode=0o700)
    started, failed, ran = [], [], 0
    try:
        for i, c in enumerate(cmds):
            cwd = os.path.abspath(a.source) if c.get("in the checkout") else main_dir
            words = shlex.split(c.get("runs", c["command"]))
            if len(words) >= 3 and words[0].endswith("launch-wall.sh") and words[2] == "start":
                started.append(words[1])
            log = os.path.join(work, f"{i:02d}.log")
            ok, what = run(c, env, cwd, log, a.source)
            ran += 0 if c.get("is the CI") else 1
            print(f"{'ok  ' if ok else 'FAIL'} {c['where']}: {c.get('runs', c['command'])}  -> {what}", flush=True)
            if not ok:
                failed.append(c)
                if os.path.exists(log):
                    tail = open(log, errors="replace").read().splitlines()[-25:]
                    print("     | " + "\n     | ".join(tail), flush=True)
    finally:
        stop_walls(started, env, main_dir)
    own = sum(1 for c in cmds if c.get("is the CI"))
    print(f"docs: {doc}: {len(cmds)} commands found, {ran} run here ({own} by .ci/run), "
          f"{len(cmds) - len(failed)} passed")
    if failed:
        print(f"docs: kept {work}", file=sys.stderr)
        return 1
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
