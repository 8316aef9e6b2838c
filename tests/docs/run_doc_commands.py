#!/usr/bin/env python3
"""Runs the command blocks of a Markdown file the way a reader would, and
checks that each command exits as the document says (docs/developing.md,
"Docs that run").

A fenced block marked `sh` holds commands, one per line (a trailing `\\`
continues it); every other block says what it is (`json`, `text`, ...), and a
block with no language at all is an error, so no command hides from the test.
Commands run in order, from a copy of the repository's configs/, scripts/
and docs/ with build/ and ../shared linked in (outputs stay in the copy),
with the local walls' head ports moved to free ones (VOLTUNE_CONFIG_DIR
points `--demo` at them too). A comment on a command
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
import signal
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
        proc = subprocess.Popen(argv, cwd=cwd, env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            rc = proc.wait(timeout=cmd["timeout"])
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)  # the command and everything it started
            proc.wait()
            return False, f"still running after {cmd['timeout']} s"
    seconds = time.monotonic() - started
    if rc not in cmd["exit"]:
        return False, f"exit {rc}, the doc says {'|'.join(map(str, sorted(cmd['exit'])))} ({seconds:.0f} s)"
    return True, f"exit {rc} ({seconds:.0f} s)"


def stop_walls(started, env, cwd):
    for wall in started:
        subprocess.run(["scripts/launch-wall.sh", wall, "stop"], cwd=cwd, env=env,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=60)


def self_test():
    """The runner on planted docs: what passes must pass, what fails must fail."""
    def tree(doc_text):
        root = tempfile.mkdtemp(prefix="voltune-docs-self.")
        for d in ("configs", "scripts", "docs", "tests/support", ".ci", "build"):
            os.makedirs(os.path.join(root, d))
        shutil.copy(os.path.join(os.path.dirname(__file__), "../support/free_ports.py"),
                    os.path.join(root, "tests/support"))
        open(os.path.join(root, ".ci/run"), "w").write("exec scripts/test.sh\n")
        open(os.path.join(root, "scripts/test.sh"), "w").write("#!/bin/sh\n")
        open(os.path.join(root, "doc.md"), "w").write(doc_text)
        return root

    def outcome(doc_text):
        root = tree(doc_text)
        r = subprocess.run([sys.executable, __file__, "--doc", "doc.md", "--source", root,
                            "--build", os.path.join(root, "build")], capture_output=True, text=True)
        shutil.rmtree(root, ignore_errors=True)
        return r.returncode, r.stdout + r.stderr

    cases = [
        ("passes", 0, "```sh\ntrue\necho a \\\n  b   # two lines, one command\n```\n", "2 commands found, 2 run"),
        ("a failing command", 1, "```sh\nfalse\n```\n", "exit 1, the doc says 0"),
        ("the exit the doc promises", 0, "```sh\nexit 3   # none fits [ci: exit 0|3]\n```\n", "1 passed"),
        ("another exit", 1, "```sh\nexit 4   # [ci: exit 0|3]\n```\n", "exit 4, the doc says 0|3"),
        ("the small variant", 0, "```sh\nsleep 600   # [ci: runs true]\n```\n", "1 passed"),
        ("adds", 1, "```sh\ntest x =   # [ci: adds y]\n```\n", "exit 1"),
        ("a timeout", 1, "```sh\nsleep 5   # [ci: timeout 1]\n```\n", "still running after 1 s"),
        ("no language", 1, "```\nrm -rf /nowhere\n```\n", "without a language"),
        ("an elided command", 1, "```sh\nrender --volume x ...\n```\n", "'...' in a command"),
        ("an unknown clause", 1, "```sh\ntrue  # [ci: maybe]\n```\n", "unknown [ci: ...] clause"),
        ("the CI's own", 0, "```sh\nscripts/test.sh   # [ci: is the CI]\n```\n", "run by .ci/run"),
        ("not the CI's", 1, "```sh\nscripts/other.sh   # [ci: is the CI]\n```\n", "runs 'scripts/other.sh'"),
        ("json is not run", 0, "```json\n{\"a\": 1}\n```\n", "no command blocks"),
    ]
    bad = 0
    for name, want_rc, text, want_out in cases:
        rc, out = outcome(text)
        ok = rc == want_rc and want_out in out
        bad += 0 if ok else 1
        print(f"{'ok  ' if ok else 'FAIL'} self-test {name}: exit {rc}" + ("" if ok else f"\n{out}"))
    return 1 if bad else 0


def main():
    if sys.argv[1:] == ["--self-test"]:
        return self_test()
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
    # VOLTUNE_CONFIG_DIR: `--demo` reads the copy's local wall (free ports),
    # not the source tree's the binary was built from.
    env.update(XDG_RUNTIME_DIR=os.path.join(work, "run"), XDG_CACHE_HOME=os.path.join(work, "cache"),
               VOLTUNE_BUILD_DIR=os.path.abspath(a.build), VOLTUNE_CONFIG_DIR=os.path.join(main_dir, "configs"))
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
