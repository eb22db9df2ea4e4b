#!/usr/bin/env python3
"""doc/cli.md holds every command's --help verbatim between `<!-- help: COMMAND -->` and `<!-- /help -->`
markers, so the reference cannot drift from the binary. check: every command of `clunk --help` (and the
subcommands of sweep and study) has its block, and each block equals the binary's help; --write rewrites
the blocks from the binary. The binary's path in the usage line is written as `clunk`.

Usage: cli_doc.py CLUNK_BINARY DOC_CLI_MD [--write]"""
import re
import subprocess
import sys


def help_text(binary, command):
    p = subprocess.run([binary, *command.split(), "--help"], capture_output=True, text=True, timeout=60)
    if p.returncode != 0:
        sys.exit(f"FAIL cli-doc: '{command} --help' exited {p.returncode}: {p.stderr}")
    return p.stdout.replace(binary, "clunk").rstrip("\n")


def subcommands(text):
    """The names listed under 'Subcommands:' of a help text."""
    part = text.split("Subcommands:", 1)
    return re.findall(r"^  ([a-z][a-z-]*)  ", part[1], re.M) if len(part) == 2 else []


def commands(binary):
    out = []
    for c in subcommands(help_text(binary, "")):
        out.append(c)
        out += [f"{c} {s}" for s in subcommands(help_text(binary, c))]
    return out


BLOCK = re.compile(r"(<!-- help: ([a-z -]+?) -->\n)```\n((?:(?!```).)*?)\n```\n(<!-- /help -->)", re.S)


def main():
    binary, path = sys.argv[1], sys.argv[2]
    write = "--write" in sys.argv[3:]
    doc = open(path, encoding="utf-8").read()
    want = commands(binary)
    have = [m.group(2) for m in BLOCK.finditer(doc)]
    missing = [c for c in want if c not in have]
    extra = [c for c in have if c not in want]
    if missing or extra:
        sys.exit(f"FAIL cli-doc: {path} lacks the help of {missing}, or has blocks of no command {extra}")
    stale = []

    def block(m):
        text = help_text(binary, m.group(2))
        if text != m.group(3):
            stale.append(m.group(2))
        return f"{m.group(1)}```\n{text}\n```\n{m.group(4)}"

    new = BLOCK.sub(block, doc)
    if write:
        open(path, "w", encoding="utf-8").write(new)
        print(f"wrote {path}: {len(want)} commands, {len(stale)} blocks changed")
    elif stale:
        sys.exit(f"FAIL cli-doc: the help in {path} differs from the binary's for {stale} "
                 f"(regenerate: python3 tests/cli_doc.py build/tools/clunk {path} --write)")
    else:
        print(f"ok   cli-doc: {len(want)} commands' help in {path} equal the binary's")


main()
