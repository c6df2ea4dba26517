import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_starts_with_the_two_commands():
    text = README.read_text()
    first_block = re.search(r"```bash\n(.*?)```", text, re.S).group(1)
    commands = [line for line in first_block.splitlines() if line and not line.startswith("#")]
    assert len(commands) == 2
    assert "asmm demo" in commands[0] and "pytest" in commands[1]
    assert "pytest -q" in (README.parent / ".ci" / "run").read_text()


def test_readme_gives_the_live_command_next():
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(), re.S)
    commands = [line for line in blocks[1].splitlines() if line and not line.startswith("#")]
    assert len(commands) == 1 and commands[0].endswith("asmm live") and '".[live]"' in commands[0]


def _python_block(containing: str) -> str:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    return next(b for b in blocks if containing in b)


def test_readme_black_box_example_runs(capsys):
    exec(compile(_python_block("BlackBoxChain"), "README.md", "exec"), {})
    first, second = capsys.readouterr().out.splitlines()
    reached, steps, residual = first.split()
    assert reached == "True" and float(residual) < 0.05
    assert second == "GSMM(chain='black-box chain', direction='finite-difference gradient')"


def test_readme_gesture_example_runs(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("ASMM_CACHE_DIR", str(tmp_path / "cache"))
    exec(compile(_python_block("Scheduler"), "README.md", "exec"), {})
    reached, duration = capsys.readouterr().out.split()
    assert reached == "True" and float(duration) > 0
    assert (tmp_path / "hello.mp4").stat().st_size > 0
