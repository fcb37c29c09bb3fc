"""The user's manual (docs/, mkdocs.yml) and the README cannot rot: every example in them runs, and the
site builds.

Fenced code blocks in README.md and docs/*.md are collected by a small parser (stdlib only) and run:

- ``python``: the blocks of one page run in order in one namespace (cwd: a temporary directory per page).
  A top-level expression whose last line ends in ``# -> TEXT`` must have ``repr(value)`` matching TEXT.
- ``bash`` / ``sh``: the block runs as one script (``bash -euo pipefail``), same cwd, with the venv's
  ``bin`` (the directory of ``sys.executable``) first on PATH; it must exit 0.
- ``console``: each ``$ command`` line (``\\``-continued) runs like a bash block; the lines after it up to
  the next ``$`` are its expected stdout.
- A runnable block followed (blank lines between allowed) by an ``output`` block: its stdout must match.

Expected text matches line by line after trailing spaces are stripped; ``...`` inside a line matches any
characters, a line that is only ``...`` any number of lines. Not run: ``text`` and any other language, and
blocks flagged ``skip`` (``{.python .skip}``, ``{.bash .skip}``; the page says they are illustrations).
Blocks that use Mitsuba (``tmsnets render``, ``mitsuba``) are skipped when Mitsuba or Dr.Jit's LLVM backend
is missing, blocks that use Dask when dask.distributed is missing.
"""
from __future__ import annotations

import ast
import contextlib
import html
import io
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
BIN = Path(sys.executable).parent
PAGES = sorted(p for p in DOCS.rglob("*.md"))
RUN_LANGS = {"python", "bash", "sh", "console"}
KNOWN_LANGS = RUN_LANGS | {"output", "text", "c", "json", "xml", "toml", "yaml", "rust", "ini"}
BLOCK_TIMEOUT = 60  # seconds; every example is meant to take well under 5
TIMINGS: list[tuple[float, str]] = []


class DocExampleError(AssertionError):
    """An example of the manual failed (raised, exited non-zero, or printed something else)."""


@dataclass
class Block:
    lang: str
    flags: list[str]
    code: str
    line: int  # 1-based line of the opening fence
    source: str = "<string>"
    output: str | None = None  # the expected stdout (from a following ``output`` block)

    @property
    def where(self) -> str:
        return f"{self.source}:{self.line}"

    @property
    def runnable(self) -> bool:
        return self.lang in RUN_LANGS and "skip" not in self.flags


_OPEN = re.compile(r"^(?P<indent>[ \t]*)(?P<fence>`{3,}|~{3,})\s*(?P<info>[^`]*?)\s*$")


def parse_info(info: str) -> tuple[str, list[str]]:
    """``python skip`` or ``{ .python .skip }`` -> ("python", ["skip"]); key=value options are ignored."""
    info = info.strip()
    if info.startswith("{"):
        words = re.findall(r"(?<![\w=\"'])\.([\w+-]+)", info)
    else:
        words = [w for w in info.split() if "=" not in w]
    return (words[0].lower() if words else ""), [w.lower() for w in words[1:]]


def parse_markdown(text: str, source: str = "<string>") -> list[Block]:
    """Every fenced block of a Markdown text, in order, each runnable one with its expected output."""
    lines = text.splitlines()
    blocks: list[Block] = []
    gaps: list[bool] = []  # whether only blank lines separate block i from block i-1
    last_end = -10
    i = 0
    while i < len(lines):
        m = _OPEN.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence = len(m["indent"].expandtabs()), m["fence"]
        lang, flags = parse_info(m["info"])
        close = re.compile(rf"^[ \t]*{re.escape(fence[0])}{{{len(fence)},}}\s*$")
        body, j = [], i + 1
        while j < len(lines) and not close.match(lines[j]):
            body.append(lines[j])
            j += 1
        if j == len(lines):
            raise DocExampleError(f"{source}:{i + 1}: unterminated code fence")
        body = [ln[indent:] if ln[:indent].strip() == "" else ln.lstrip() for ln in body]
        gaps.append(all(not ln.strip() for ln in lines[last_end + 1:i]) if last_end >= 0 else False)
        blocks.append(Block(lang, flags, "\n".join(body) + "\n", i + 1, source))
        last_end = j
        i = j + 1
    out: list[Block] = []
    for k, b in enumerate(blocks):
        if b.lang == "output":
            prev = blocks[k - 1] if k else None
            if prev is None or not gaps[k] or prev.lang not in RUN_LANGS:
                raise DocExampleError(f"{b.where}: an output block must follow a python/bash/console block")
            prev.output = b.code
            continue
        out.append(b)
    return out


def _pattern(expected: str) -> re.Pattern:
    rx = ""
    for ln in expected.strip("\n").splitlines():
        ln = ln.rstrip()
        if ln.strip() == "...":
            rx += r"(?:[^\n]*\n)*?"
        else:
            rx += ".*".join(re.escape(part) for part in ln.split("...")) + r"\n"
    return re.compile(rx)


def _normal(text: str) -> str:
    return "\n".join(ln.rstrip() for ln in text.strip("\n").splitlines()) + "\n"


def check_output(actual: str, expected: str, where: str) -> None:
    if not _pattern(expected).fullmatch(_normal(actual)):
        raise DocExampleError(f"{where}: the output differs.\n--- expected\n{expected}--- got\n{actual}")


def needs(block: Block) -> str | None:
    """What a block needs beyond tmsnets: 'mitsuba', 'dask' or None."""
    if re.search(r"tmsnets render\b|mitsuba", block.code) or "mitsuba" in block.flags:
        return "mitsuba"
    if re.search(r"\bdask\b", block.code) or "dask" in block.flags:
        return "dask"
    return None


def _have(what: str) -> str | None:
    """None if `what` is usable, else the reason to skip."""
    code = {
        "mitsuba": "import drjit as dr, mitsuba; import sys; sys.exit(0 if dr.has_backend(dr.JitBackend.LLVM) else 1)",
        "dask": "import dask.distributed",
    }[what]
    r = subprocess.run([sys.executable, "-c", code], capture_output=True)
    return None if r.returncode == 0 else f"{what} (or its LLVM backend) is not available"


_HAVE: dict[str, str | None] = {}


def _env() -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{BIN}{os.pathsep}{env.get('PATH', '')}"
    env.update(COLUMNS="100", NO_COLOR="1", PYTHONUNBUFFERED="1", NO_MKDOCS_2_WARNING="1")
    return env


def run_shell(code: str, cwd: Path, where: str, expected: str | None = None) -> str:
    try:
        r = subprocess.run(["bash", "-euo", "pipefail", "-c", code], cwd=cwd, env=_env(), capture_output=True,
                           text=True, timeout=BLOCK_TIMEOUT)
    except subprocess.TimeoutExpired:
        raise DocExampleError(f"{where}: timed out after {BLOCK_TIMEOUT} s:\n{code}") from None
    if r.returncode != 0:
        raise DocExampleError(f"{where}: exit code {r.returncode}:\n{code}\n--- stdout\n{r.stdout}--- stderr\n{r.stderr}")
    if expected is not None:
        check_output(r.stdout, expected, where)
    return r.stdout


def console_commands(code: str) -> list[tuple[str, str]]:
    """``$ cmd`` lines (with ``\\`` continuations) and the output lines that follow each."""
    cmds: list[list[str]] = []
    lines = code.splitlines()
    i = 0
    while i < len(lines):
        ln = lines[i]
        if ln.startswith("$ "):
            cmd = [ln[2:]]
            while cmd[-1].endswith("\\") and i + 1 < len(lines):
                i += 1
                cmd.append(lines[i])
            cmds.append(["\n".join(cmd), ""])
        elif cmds:
            cmds[-1][1] += ln + "\n"
        elif ln.strip():
            raise DocExampleError(f"console block: output before the first '$ ' command: {ln!r}")
        i += 1
    return [(c, o) for c, o in cmds]


def run_python(code: str, ns: dict, where: str, expected: str | None = None) -> str:
    tree = ast.parse(code, filename=where)
    src = code.splitlines()
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        for stmt in tree.body:
            arrow = re.search(r"#\s*->\s*(.*?)\s*$", src[stmt.end_lineno - 1])
            try:
                if isinstance(stmt, ast.Expr) and arrow:
                    value = eval(compile(ast.Expression(stmt.value), where, "eval"), ns)
                    check_output(repr(value) + "\n", arrow[1] + "\n", f"{where} (line {stmt.lineno} of the block)")
                else:
                    exec(compile(ast.Module([stmt], type_ignores=[]), where, "exec"), ns)
            except DocExampleError:
                raise
            except Exception as e:
                raise DocExampleError(f"{where} (line {stmt.lineno} of the block): {type(e).__name__}: {e}") from e
    if expected is not None:
        check_output(buf.getvalue(), expected, where)
    return buf.getvalue()


def run_blocks(blocks: list[Block], cwd: Path) -> int:
    """Run the runnable blocks in order (python ones in one namespace); how many ran. Skips (pytest.skip)
    nothing itself: blocks whose requirement is missing are passed over, and reported by the caller."""
    ns: dict = {"__name__": "__docs__"}
    ran = 0
    old = os.getcwd()
    os.chdir(cwd)
    try:
        for b in blocks:
            if not b.runnable:
                continue
            need = needs(b)
            if need:
                if need not in _HAVE:
                    _HAVE[need] = _have(need)
                if _HAVE[need]:
                    continue
            t0 = time.perf_counter()
            if b.lang == "python":
                run_python(b.code, ns, b.where, b.output)
            elif b.lang == "console":
                for cmd, out in console_commands(b.code):
                    run_shell(cmd, cwd, b.where, out if out.strip() else None)
            else:
                run_shell(b.code, cwd, b.where, b.output)
            TIMINGS.append((time.perf_counter() - t0, b.where))
            ran += 1
    finally:
        os.chdir(old)
    return ran


# --- the manual's examples ---------------------------------------------------------------------------

EXAMPLE_PAGES = [ROOT / "README.md", *PAGES]  # the README's examples run too


@pytest.mark.parametrize("page", EXAMPLE_PAGES, ids=[str(p.relative_to(ROOT)) for p in EXAMPLE_PAGES])
def test_examples(page, tmp_path):
    blocks = parse_markdown(page.read_text(), str(page.relative_to(ROOT)))
    for b in blocks:
        assert b.lang, f"{b.where}: a code block without a language (use text for an illustration)"
        assert b.lang in KNOWN_LANGS, f"{b.where}: unknown language {b.lang!r}"
    runnable = [b for b in blocks if b.runnable]
    ran = run_blocks(blocks, tmp_path)
    if runnable and not ran:
        pytest.skip(f"{page.name}: every example needs {', '.join(sorted({needs(b) for b in runnable}))}")


def test_every_page_opens_with_a_sentence():
    """Each page starts with its title and then one or two sentences for its reader (not a code block)."""
    for page in PAGES:
        if page.name == "conventions.md":  # kept as it is (also linked from README)
            continue
        lines = [ln for ln in page.read_text().splitlines() if ln.strip()]
        assert lines[0].startswith("# "), f"{page}: no title"
        assert not lines[1].startswith(("```", "#", "|", "-", ":::", "--8<--")), f"{page}: no opening sentence"


# --- the collector itself: broken examples must fail ---------------------------------------------------

BROKEN = {
    "python raises": "```python\nx = 1\nraise RuntimeError('boom')\n```\n",
    "python arrow": "```python\n1 + 1  # -> 3\n```\n",
    "python output": "```python\nprint('a')\n```\n\n```output\nb\n```\n",
    "bash exit": "```bash\ntrue\nfalse\necho never\n```\n",
    "bash output": "```bash\necho hello\n```\n```output\nworld\n```\n",
    "console output": "```console\n$ echo one\ntwo\n```\n",
    "console exit": "```console\n$ tmsnets points --construction nosuch --m 3\n```\n",
    "cli output": "```bash\ntmsnets points --construction new --m 2\n```\n\n```output\n0.0 0.0\n0.5 0.5\n```\n",
    "shared namespace": "```python\na = 1\n```\n\nText.\n\n```python\nprint(b)\n```\n",
}


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_collector_fails_on_broken_examples(name, tmp_path):
    with pytest.raises(DocExampleError):
        run_blocks(parse_markdown(BROKEN[name], name), tmp_path)


def test_collector_passes_good_examples(tmp_path):
    md = """
Text.

```python
import tmsnets as tn
n = tn.construction("new", 4)
n.d2()  # -> 13
print(n.d2() + 1)
```

```output
14
```

```{ .python .skip }
raise RuntimeError("an illustration: not run")
```

```text
not run either
```

```console
$ echo a \\
    b
a b
$ echo "$((1 + 1))"
2
```

```bash
tmsnets points --construction new --m 2 > p.txt
head -n 1 p.txt
```

```output
0.0 ...
...
```

```python
print(open("p.txt").read().count("\\n"))  # the same cwd as the shell blocks of the page
```

```output
4
```
"""
    blocks = parse_markdown(md, "good")
    assert [b.lang for b in blocks] == ["python", "python", "text", "console", "bash", "python"]
    assert blocks[1].flags == ["skip"] and not blocks[1].runnable
    assert blocks[0].output == "14\n"
    assert run_blocks(blocks, tmp_path) == 4


def test_collector_rejects_malformed_markdown():
    with pytest.raises(DocExampleError, match="unterminated"):
        parse_markdown("```python\nx = 1\n")
    with pytest.raises(DocExampleError, match="must follow"):
        parse_markdown("```output\n1\n```\n")


# --- the site: strict build, every CLI command and public name documented --------------------------------

def _commands(cmd, path):
    import click

    yield " ".join(path)
    if isinstance(cmd, click.Group):
        for name, sub in cmd.commands.items():
            yield from _commands(sub, path + [name])


def _text(path: Path) -> str:
    return html.unescape(re.sub(r"<[^>]+>", " ", path.read_text()))


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    r = subprocess.run(["bash", str(ROOT / "scripts" / "docs.sh"), str(out)], cwd=ROOT, env=_env(),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"scripts/docs.sh failed:\n{r.stdout}\n{r.stderr}"
    return out


def test_site_builds(site):
    assert (site / "index.html").exists()
    assert (site / "reference" / "cli" / "index.html").exists()


def test_cli_reference_has_every_command(site):
    from tmsnets.cli import cli

    text = re.sub(r"\s+", " ", _text(site / "reference" / "cli" / "index.html"))
    missing = [c for c in _commands(cli, ["tmsnets"]) if c not in text]
    assert not missing, f"commands missing from the CLI reference: {missing}"


API_PAGES = {  # module -> the page (under reference/api/) that documents it
    "tmsnets": "tmsnets", "tmsnets.catalog": "catalog", "tmsnets.sequence": "sequence",
    "tmsnets.io.formats": "io", "tmsnets.mitsuba": "mitsuba",
}


@pytest.mark.parametrize("module", sorted(API_PAGES))
def test_api_reference_has_every_public_name(site, module):
    import ast as _ast

    path = ROOT / "python" / Path(*module.split(".")) / "__init__.py"
    if not path.exists():
        path = path.parent.with_suffix(".py")
    # __all__ read statically (importing tmsnets.mitsuba would need Mitsuba); tmsnets' is built from api's
    names = _static_all(path)
    if module == "tmsnets":
        names += _static_all(ROOT / "python" / "tmsnets" / "api.py")
    if not names:  # no __all__: the public functions and classes
        tree = _ast.parse(path.read_text())
        names = [n.name for n in tree.body if isinstance(n, (_ast.FunctionDef, _ast.ClassDef))
                 and not n.name.startswith("_")]
    assert names, module
    pages = sorted((site / "reference" / "api").rglob("index.html"))
    text = " ".join(_text(p) for p in pages)
    missing = [n for n in names if not re.search(rf"\b{re.escape(n)}\b", text)]
    assert not missing, f"{module}: public names missing from the API reference: {missing}"


def _static_all(path: Path) -> list[str]:
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
            v = node.value
            lists = [v] if isinstance(v, ast.List) else [x for x in ast.walk(v) if isinstance(x, ast.List)]
            return [e.value for lst in lists for e in lst.elts if isinstance(e, ast.Constant)]
    return []


def test_zz_report_timings():
    """Not a check: the slowest examples (run with -s to see them)."""
    for t, where in sorted(TIMINGS, reverse=True)[:5]:
        print(f"{t:6.2f} s  {where}")
