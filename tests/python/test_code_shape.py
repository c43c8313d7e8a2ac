"""The code's shape (issue: architecture for the next contributor): no function in
the library, the bindings or the Python package longer than MAX_LINES lines unless
a comment right above it says why ("long: <reason>")."""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MAX_LINES = 80
EXCUSE = re.compile(r"(#|//)\s*long:\s*\S")


def _excused(lines, first):
    """A "long: why" comment on one of the three lines above line `first` (1-based)."""
    return any(EXCUSE.search(lines[i]) for i in range(max(0, first - 4), first - 1))


def python_functions():
    for path in sorted((ROOT / "python" / "ikswitch").rglob("*.py")):
        text = path.read_text()
        lines = text.splitlines()
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                first = min([node.lineno] + [d.lineno for d in node.decorator_list])
                yield path, node.name, first, node.end_lineno - first + 1, _excused(lines, first)


# A C++ function definition: a line that ends a parameter list and opens a body at
# namespace or class level (control statements and lambdas inside bodies are not
# at that depth). Comments and string literals are blanked first. A function counts
# from the first line of its signature, where its "long:" excuse sits above.
_OPENS_BODY = re.compile(r"\)\s*(const\s*)?(override\s*)?(noexcept\s*)?(->\s*[\w:<>]+\s*)?\{\s*$")
_CONTROL = re.compile(r"^\s*(\}?\s*else|if|for|while|switch|catch|do|try)\b")


def _signature_start(lines, i):
    """The first line of the signature whose body opens on line i (0-based): the
    lines above it that continue a parameter list or an initialiser list."""
    while i > 0:
        above = lines[i - 1].strip()
        if not above or above.startswith(("//", "/*", "*", "#")) or above.endswith((";", "{", "}")) \
                or re.fullmatch(r"(public|private|protected)\s*:", above):
            break
        i -= 1
    return i


def _code(line):
    line = re.sub(r'"([^"\\]|\\.)*"', '""', line)
    return re.sub(r"//.*", "", line)


def cpp_functions():
    files = sorted((ROOT / "cpp").rglob("*.cpp")) + sorted((ROOT / "cpp").rglob("*.hpp")) + \
        sorted((ROOT / "python" / "src").rglob("*.cpp"))
    for path in files:
        lines = path.read_text().splitlines()
        depth, start, start_depth, in_comment = 0, None, 0, False
        for i, raw in enumerate(lines):
            line = raw
            if in_comment:
                if "*/" not in line:
                    continue
                line, in_comment = line.split("*/", 1)[1], False
            line = re.sub(r"/\*.*?\*/", "", line)
            if "/*" in line:
                line, in_comment = line.split("/*", 1)[0], True
            code = _code(line)
            if start is None and depth <= 2 and _OPENS_BODY.search(code) and not _CONTROL.match(code):
                start, start_depth = i, depth
            depth += code.count("{") - code.count("}")
            if start is not None and i > start and depth <= start_depth:
                first = _signature_start(lines, start)
                n = i - first + 1
                yield path, lines[first].strip()[:60], first + 1, n, _excused(lines, first + 1)
                start = None


def _long(functions):
    return [f"{p.relative_to(ROOT)}:{first} {name} ({n} lines)" for p, name, first, n, excused in functions
            if n > MAX_LINES and not excused]


def test_python_functions_are_short():
    assert _long(python_functions()) == []


def test_cpp_functions_are_short():
    assert _long(cpp_functions()) == []


def test_the_checker_finds_a_long_function(tmp_path, monkeypatch):
    """The C++ scanner sees a function of 90 lines and its excuse."""
    body = "\n".join(f"  x += {i};" for i in range(90))
    src = tmp_path / "cpp" / "a.cpp"
    src.parent.mkdir()
    src.write_text(f"namespace n {{\nint f(int x) {{\n{body}\n  return x;\n}}\n}}\n")
    monkeypatch.setattr(__import__(__name__), "ROOT", tmp_path)
    (tmp_path / "python" / "src").mkdir(parents=True)
    found = list(cpp_functions())
    assert [(name, n) for _, name, _, n, _ in found] == [("int f(int x) {", 93)]
    src.write_text(f"namespace n {{\n// long: a table\nint f(int x) {{\n{body}\n  return x;\n}}\n}}\n")
    assert [excused for *_, excused in cpp_functions()] == [True]
