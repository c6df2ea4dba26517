import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_starts_with_the_two_commands():
    text = README.read_text()
    first_block = re.search(r"```bash\n(.*?)```", text, re.S).group(1)
    commands = [line for line in first_block.splitlines() if line and not line.startswith("#")]
    assert len(commands) == 2
    assert "asmm reproduce" in commands[0] and "pytest" in commands[1]
    assert "pytest -q" in (README.parent / ".ci" / "run").read_text()


def test_readme_python_example_runs(capsys):
    code = re.search(r"```python\n(.*?)```", README.read_text(), re.S).group(1)
    exec(compile(code, "README.md", "exec"), {})
    reached, steps, residual = capsys.readouterr().out.split()
    assert reached == "True" and float(residual) < 0.05
