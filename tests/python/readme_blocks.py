"""The code blocks of the README and of docs/*.md, and how the README test runs them.

A fenced block is code if its language is a shell (sh, bash, shell) or Python; TOML blocks are
data and are parsed; blocks without a language (diagrams) are text. HTML comments on the lines
right above a block (invisible on the rendered page) tell the test how to run it, each with its
reason after a colon:

    <!-- test: skip: REASON -->                           not run (counted and reported)
    <!-- test: drop `TEXT`: REASON -->                    the block's lines containing TEXT are not run
    <!-- test: replace `OLD` by `NEW`: REASON -->         OLD replaced by NEW before the block runs
    <!-- test: append `ARGS` to `PREFIX`: REASON -->      ARGS added to every command line starting
                                                          with PREFIX (before its trailing comment)

A directive without a reason, or one whose text matches nothing in its block, fails the test,
so a shortened or skipped block always says why and a directive cannot go stale. The blocks of
one section (a `## ` heading) run in order in one directory, so a later block may use the files
an earlier one wrote.
"""
import re
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))

SHELL = ("sh", "bash", "shell")
PYTHON = ("python", "py")
DATA = ("toml",)

_FENCE = re.compile(r"^```(\S*)\s*$")
_DIRECTIVE = re.compile(r"^<!--\s*test:\s*(.*?)\s*-->\s*$")
_FORMS = {
    "skip": re.compile(r"^skip:\s*(?P<reason>.*)$"),
    "drop": re.compile(r"^drop `(?P<text>[^`]+)`:\s*(?P<reason>.*)$"),
    "replace": re.compile(r"^replace `(?P<old>[^`]+)` by `(?P<new>[^`]*)`:\s*(?P<reason>.*)$"),
    "append": re.compile(r"^append `(?P<args>[^`]+)` to `(?P<prefix>[^`]+)`:\s*(?P<reason>.*)$"),
}


class DirectiveError(ValueError):
    pass


@dataclass
class Directive:
    verb: str
    reason: str
    args: dict
    where: str


@dataclass
class Block:
    doc: Path
    line: int            # the opening fence's line, 1-based
    lang: str
    code: str
    section: str
    directives: list = field(default_factory=list)

    @property
    def where(self):
        return f"{self.doc.relative_to(ROOT)}:{self.line}"

    @property
    def kind(self):
        if self.lang in SHELL:
            return "shell"
        if self.lang in PYTHON:
            return "python"
        if self.lang in DATA:
            return "data"
        return "text"

    @property
    def skip_reason(self):
        for d in self.directives:
            if d.verb == "skip":
                return d.reason
        return None

    def runnable(self):
        """The block's code with its directives applied (DirectiveError if one is stale)."""
        lines = self.code.splitlines()
        for d in self.directives:
            if d.verb == "drop":
                kept = [ln for ln in lines if d.args["text"] not in ln]
                if len(kept) == len(lines):
                    raise DirectiveError(f"{d.where}: drop `{d.args['text']}` matches no line of the block")
                lines = kept
            elif d.verb == "replace":
                text = "\n".join(lines)
                if d.args["old"] not in text:
                    raise DirectiveError(f"{d.where}: replace `{d.args['old']}` is not in the block")
                lines = text.replace(d.args["old"], d.args["new"]).splitlines()
            elif d.verb == "append":
                hits = 0
                for i, ln in enumerate(lines):
                    if ln.lstrip().startswith(d.args["prefix"]):
                        command, sep, comment = ln.partition(" #")
                        lines[i] = f"{command.rstrip()} {d.args['args']}" + (f"  #{comment}" if sep else "")
                        hits += 1
                if not hits:
                    raise DirectiveError(f"{d.where}: append: no line starts with `{d.args['prefix']}`")
        return "\n".join(lines) + "\n"


def parse_directive(text, where):
    for verb, form in _FORMS.items():
        m = form.match(text)
        if m:
            args = m.groupdict()
            reason = args.pop("reason").strip()
            if not reason:
                raise DirectiveError(f"{where}: `test: {verb}` needs a reason after the colon")
            return Directive(verb, reason, args, where)
    raise DirectiveError(f"{where}: unknown test directive {text!r} (skip, drop, replace, append; see {__name__})")


def blocks(doc, text=None):
    """Every fenced block of `doc` (its text read unless given), with its directives."""
    text = doc.read_text() if text is None else text
    lines = text.splitlines()
    out = []
    section = "(top)"
    pending = []         # directives seen on the lines right above
    i = 0
    while i < len(lines):
        line = lines[i]
        m = _FENCE.match(line)
        if m:
            start = i
            i += 1
            body = []
            while i < len(lines) and not lines[i].startswith("```"):
                body.append(lines[i])
                i += 1
            if i == len(lines):
                raise DirectiveError(f"{doc.name}:{start + 1}: a fenced block that is never closed")
            out.append(Block(doc, start + 1, m.group(1).lower(), "\n".join(body) + "\n", section, pending))
            pending = []
        else:
            d = _DIRECTIVE.match(line)
            if d:
                pending.append(parse_directive(d.group(1), f"{doc.name}:{i + 1}"))
            elif line.strip():
                if pending:
                    raise DirectiveError(f"{pending[0].where}: a test directive not right above a fenced block")
                if line.startswith("## ") or line.startswith("# "):
                    section = line.lstrip("#").strip()
        i += 1
    if pending:
        raise DirectiveError(f"{pending[0].where}: a test directive after the last block")
    return out


def all_blocks():
    return [b for doc in DOCS for b in blocks(doc)]


def sections(blocks_):
    """{(doc, section): [blocks in order]} of the code blocks that run."""
    out = {}
    for b in blocks_:
        if b.kind in ("shell", "python") and b.skip_reason is None:
            out.setdefault((b.doc.relative_to(ROOT).as_posix(), b.section), []).append(b)
    return out
