"""The README's Python example runs as printed, and prints what its comments say."""

import contextlib
import io
import os
import re
import warnings

import envlight
from conftest import REPO


def readme_example():
    text = (REPO / "README.md").read_text()
    section = text[text.index("\n## Python\n"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_readme_python_example_runs_and_prints_its_comments(tmp_path):
    code = readme_example()
    out = io.StringIO()
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with contextlib.redirect_stdout(out), warnings.catch_warnings():
            warnings.simplefilter("ignore", envlight.EnvlightWarning)
            exec(compile(code.replace('"tests/data/', f'"{REPO}/tests/data/'), "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    assert (tmp_path / "city.gltf").exists()
    printed = out.getvalue().splitlines()
    # Each print's comment starts with what it prints (numbers as far as the comment gives them).
    comments = [line.split("# ", 1)[1] for line in code.splitlines() if line.startswith("print(")]
    assert len(printed) == len(comments)
    for got, said in zip(printed, comments):
        head = said.split(":")[0].split(", ...")[0].strip()
        numbers_said = re.findall(r"[-+]?\d+\.?\d*", head)
        numbers_got = re.findall(r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?", got)
        for a, b in zip(numbers_said, numbers_got):
            assert float(b) == float(a) or round(float(b), len(a.split(".")[1]) if "." in a else 0) == float(a), (got, said)
