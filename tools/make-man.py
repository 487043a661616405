#!/usr/bin/python3
"""A man page from a command's own --help, so the page and the help never disagree.

    make-man.py EXE NAME SECTIONS OUT

Runs `EXE --version` and `EXE --help`, and `EXE SUB --help` for every subcommand the help lists
(CLI11's layout: a description line, `Usage: ...`, then blocks `Positionals:`, `Options:`,
`Subcommands:` of two-column entries). Writes the roff page OUT: NAME (the help's first line),
SYNOPSIS, DESCRIPTION, ARGUMENTS, OPTIONS and one COMMANDS subsection per subcommand, with
the hand-written sections of the file SECTIONS (roff, what --help does not say): its first
section, DESCRIPTION, goes after SYNOPSIS, the others (FILES, EXIT STATUS, ...) at the end; and
the same page gzipped as OUT.gz (gzip -9n: no name or time stamp, so the bytes depend on the
text only). The page has no date for the same reason; its footer is `--version`'s first two
words (name and version).
"""
import gzip
import re
import subprocess
import sys


def fail(message):
    sys.stderr.write(f"make-man.py: {message}\n")
    sys.exit(1)


def run(exe, *args):
    """stdout of EXE ARGS, which must exit 0 (a --help that fails is a broken page)."""
    done = subprocess.run([exe, *args], capture_output=True, text=True)
    if done.returncode != 0:
        fail(f"`{exe} {' '.join(args)}` exited {done.returncode}: {done.stderr.strip()}")
    return done.stdout


def parse_help(text, name):
    """CLI11 help text -> (description, usage, {block title: [(term, description)]}); `name`
    replaces argv[0] in the usage line."""
    lines = text.splitlines()
    description, usage, blocks, block = [], None, {}, None
    for line in lines:
        if usage is None:
            if line.startswith("Usage: "):
                # Usage names argv[0]; the page names the command.
                usage = re.sub(r"^Usage: \S+", lambda _: name, line)
            elif line.strip():
                description.append(line.strip())
            continue
        if not line.strip():
            block = None
        elif re.fullmatch(r"[A-Z][A-Za-z ]*:", line):
            block = blocks.setdefault(line[:-1], [])
        elif block is None:
            fail(f"help text of {name}: line outside a block: {line!r}")
        elif re.match(r"  \S", line):
            # "  term   description" (two or more spaces apart), or a term alone whose
            # description follows on the next, deeper indented line.
            term, _, rest = line.strip().partition("  ")
            block.append([term, rest.strip()])
        elif block:
            block[-1][1] = (block[-1][1] + " " + line.strip()).strip()
        else:
            fail(f"help text of {name}: continuation line without an entry: {line!r}")
    if usage is None:
        fail(f"help text of {name} has no 'Usage:' line")
    return " ".join(description), usage, blocks


def roff(text):
    """Plain text as roff: backslashes and hyphens escaped, no line starting with . or '."""
    text = text.replace("\\", "\\e").replace("-", "\\-")
    return re.sub(r"^([.'])", r"\\&\1", text, flags=re.M)


def entries(items):
    out = []
    for term, description in items:
        out += [".TP", f"\\fB{roff(term)}\\fR", roff(description) or "\\&"]
    return out


def main():
    if len(sys.argv) != 5:
        fail("usage: make-man.py EXE NAME SECTIONS OUT")
    exe, name, sections_path, out_path = sys.argv[1:]
    version = run(exe, "--version").split()
    if len(version) < 2:
        fail(f"`{exe} --version` printed {' '.join(version)!r}, not NAME VERSION ...")
    description, usage, blocks = parse_help(run(exe, "--help"), name)
    unknown = set(blocks) - {"Positionals", "Options", "Subcommands"}
    if unknown:
        fail(f"help text of {name}: blocks {sorted(unknown)} have no place in the page")
    try:
        with open(sections_path, encoding="utf-8") as f:
            sections = f.read().rstrip("\n")
    except OSError as e:
        fail(f"cannot read the hand-written sections {sections_path}: {e.strerror}")
    if not sections.startswith(".SH DESCRIPTION\n"):
        fail(f"{sections_path} must begin with '.SH DESCRIPTION' (the page's description)")
    split = sections.find("\n.SH ")
    hand_description, hand_rest = (sections, "") if split < 0 else (sections[:split], sections[split + 1:])

    # NAME: "crumble: a reference DEM engine ..." -> "crumble \- a reference DEM engine ...".
    summary = re.sub(rf"^{re.escape(name)}:\s*", "", description)
    page = [
        f'.TH {name.upper()} 1 "" "{version[0]} {version[1]}" "User Commands"',
        ".SH NAME", f"{roff(name)} \\- {roff(summary)}",
        ".SH SYNOPSIS", f"\\fB{roff(usage)}\\fR",
        hand_description,
    ]
    for title, heading in (("Positionals", "ARGUMENTS"), ("Options", "OPTIONS")):
        if title in blocks:
            page += [f".SH {heading}"] + entries(blocks[title])
    if "Subcommands" in blocks:
        page += [".SH COMMANDS"]
        def command(path):
            """One COMMANDS subsection per subcommand, and per subcommand of a subcommand."""
            sub_description, sub_usage, sub_blocks = parse_help(run(exe, *path, "--help"), name)
            out = [f'.SS "{roff(name)} {roff(" ".join(path))}"', roff(sub_description),
                   ".PP", f"\\fB{roff(sub_usage)}\\fR"]
            for title in ("Positionals", "Options", "Subcommands"):
                out += entries(sub_blocks.get(title, []))
            for inner, _ in sub_blocks.get("Subcommands", []):
                out += command(path + [inner])
            return out

        for sub, _ in blocks["Subcommands"]:
            page += command([sub])
    if hand_rest:
        page.append(hand_rest)
    text = "\n".join(page) + "\n"
    with open(out_path, "w", encoding="utf-8") as f:
        f.write(text)
    with open(out_path + ".gz", "wb") as raw:
        with gzip.GzipFile(filename="", mode="wb", compresslevel=9, fileobj=raw, mtime=0) as gz:
            gz.write(text.encode("utf-8"))


if __name__ == "__main__":
    main()
