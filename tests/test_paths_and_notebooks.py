"""Project layout: paths found from anywhere; notebooks well-formed and in paper order."""
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from airfoil_delay.paths import output_dir, project_root
from airfoil_delay.regression import RESULT_TITLES

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.ipynb"))


def test_root_found_from_any_working_directory(tmp_path):
    code = "from airfoil_delay.paths import project_root; print(project_root())"
    for cwd in (ROOT, ROOT / "notebooks", tmp_path):
        out = subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True,
                             env={**os.environ, "AIRFOIL_DELAY_ROOT": ""}, check=True)
        assert Path(out.stdout.strip()) == ROOT
    bad = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
                         env={**os.environ, "AIRFOIL_DELAY_ROOT": str(tmp_path)})
    assert bad.returncode != 0 and "no data/published" in bad.stderr


def test_custom_outputs_are_separate():
    a = output_dir("figures", False, {"V": 31})
    b = output_dir("figures", False, {"V": 32})
    assert a != b and "build/custom" in a.as_posix()
    assert output_dir("figures", True) == project_root() / "figures"
    with pytest.raises(ValueError, match="kind"):
        output_dir("plots")


def _cells(nb):
    return json.loads(nb.read_text(encoding="utf-8"))["cells"]


def test_notebooks_in_paper_order():
    """One notebook per result in paper order, then supplements numbered after them."""
    order = list(RESULT_TITLES)
    for nb in NOTEBOOKS:
        m = re.match(r"(\d\d)_(fig|table)(\d\d)_", nb.name)
        if m is None:
            number = int(re.match(r"(\d\d)_(supplement|extension)_", nb.name).group(1))
            assert number > len(order), nb.name
            continue
        number, kind, k = m.groups()
        assert order.index(f"{kind}{int(k)}") + 1 == int(number), nb.name


@pytest.mark.parametrize("nb", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_structure(nb):
    cells = _cells(nb)
    meta = json.loads(nb.read_text(encoding="utf-8"))["metadata"]
    assert meta["kernelspec"]["name"] == "airfoil-delay"
    assert cells[0]["cell_type"] == "markdown"
    assert re.match(r"# ((Fig\.|Table) \d+|Supplement|Extension) — ", "".join(cells[0]["source"]))
    tagged = [c for c in cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(tagged) == 1, "exactly one papermill 'parameters' cell"
    after = cells[cells.index(tagged[0]) + 1]
    assert f'run_setting("{nb.name}", globals())' in "".join(after["source"]), \
        "the cell after the parameters checks them with run_setting, naming this notebook"
    code = [c for c in cells if c["cell_type"] == "code"]
    assert all(c.get("outputs") for c in code[1:]), "stored outputs for nbval"
    text = json.dumps([c.get("outputs") for c in code])
    for p in {str(ROOT), str(Path.home()), sys.prefix}:
        assert p + "/" not in text, f"machine path {p} in outputs"
    assert not any(o.get("output_type") == "error" for c in code for o in c["outputs"])
    source = "".join("".join(c["source"]) for c in code).replace(f'run_setting("{nb.name}"', "")
    assert "import " in source and ".ipynb" not in source and "%run" not in source
    assert "papermill" not in meta, "stored notebooks carry no papermill run metadata"


def test_readme_status_table_covers_every_result():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    rows = [line for line in readme.splitlines() if re.match(r"\| \d+ \| (Fig\.|Table) ", line)]
    assert len(rows) == len(RESULT_TITLES) == 22
    linked = set(re.findall(r"\(notebooks/([^)]+\.ipynb)\)", readme))
    assert linked == {nb.name for nb in NOTEBOOKS}, "README links exactly the notebooks that exist"
    for row, result in zip(rows, RESULT_TITLES):
        kind, k = re.match(r"(fig|table)(\d+)", result).groups()
        assert f"{'Fig.' if kind == 'fig' else 'Table'} {k} " in row, (row, result)
        has_nb = any(re.match(rf"\d\d_{kind}{int(k):02d}_", nb.name) for nb in NOTEBOOKS)
        assert ("reproduced" in row or "inputs:" in row) == has_nb, row


def test_papermill_rerun_with_other_parameters(tmp_path):
    """The README's recipe: another speed runs, writes to build/custom, leaves figures/ alone."""
    papermill = Path(sys.executable).parent / "papermill"
    if not papermill.exists():
        pytest.skip("papermill is not installed in this environment")
    before = {p.name: p.stat().st_mtime_ns for p in (ROOT / "data" / "computed").glob("*.json")}
    out = tmp_path / "t2.ipynb"
    subprocess.run([str(papermill), "-k", "airfoil-delay", "--cwd", str(ROOT / "notebooks"),
                    str(ROOT / "notebooks" / "02_table02_lqr_v30.ipynb"), str(out),
                    "-p", "V", "40", "-p", "weighting", "4"],
                   check=True, capture_output=True, text=True)
    text = out.read_text(encoding="utf-8")
    assert "differs from the paper's" in text and "build/custom/" in text
    after = {p.name: p.stat().st_mtime_ns for p in (ROOT / "data" / "computed").glob("*.json")}
    assert before == after


def _papermill(tmp_path, notebook, *args, root=None):
    papermill = Path(sys.executable).parent / "papermill"
    if not papermill.exists():
        pytest.skip("papermill is not installed in this environment")
    env = {**os.environ, "AIRFOIL_DELAY_ROOT": str(root)} if root else None
    return subprocess.run([str(papermill), "-k", "airfoil-delay", "--cwd", str(ROOT / "notebooks"),
                           str(ROOT / "notebooks" / notebook), str(tmp_path / "out.ipynb"), *args],
                          capture_output=True, text=True, env=env)


@pytest.fixture
def scratch_root(tmp_path):
    """A project root with the published data and the stored outputs, for runs to write into."""
    root = tmp_path / "root"
    for sub in ("data/published", "data/computed"):
        shutil.copytree(ROOT / sub, root / sub)
    (root / "figures").mkdir()
    return root


def test_an_unknown_parameter_is_an_error(tmp_path, scratch_root):
    run = _papermill(tmp_path, "02_table02_lqr_v30.ipynb", "-p", "Vinf", "40", root=scratch_root)
    assert run.returncode != 0 and "unknown parameter Vinf" in (run.stdout + run.stderr)


def test_the_paper_setting_however_spelled_writes_the_same_bytes(tmp_path, scratch_root):
    before = (scratch_root / "data/computed/table2.json").read_bytes()
    run = _papermill(tmp_path, "02_table02_lqr_v30.ipynb", "-p", "V", "30", "-y", "airfoil: {m: 2.049}",
                     root=scratch_root)
    assert run.returncode == 0, run.stderr[-2000:]
    assert (scratch_root / "data/computed/table2.json").read_bytes() == before


def test_a_figure_parameter_off_the_paper_leaves_the_paper_figure_alone(tmp_path, scratch_root):
    run = _papermill(tmp_path, "01_fig02_uncontrolled_stability.ipynb", "-p", "V_max", "40",
                     "-p", "dV", "2.0", root=scratch_root)
    assert run.returncode == 0, run.stderr[-2000:]
    assert not (scratch_root / "figures/fig02.png").exists()
    assert list((scratch_root / "build/custom").rglob("fig02.png"))
    assert "Not the paper's setting (V_max = 40" in (tmp_path / "out.ipynb").read_text(encoding="utf-8")


def test_an_interrupted_run_stops_and_leaves_the_stored_notebook_whole(tmp_path, scratch_root):
    import signal
    import time
    nb = tmp_path / "22_fig13_parametric_study.ipynb"
    shutil.copy(ROOT / "notebooks" / nb.name, nb)
    before = nb.read_bytes()
    proc = subprocess.Popen([sys.executable, str(ROOT / "tools" / "run_notebooks.py"), "--in-place",
                             str(nb)], env={**os.environ, "AIRFOIL_DELAY_ROOT": str(scratch_root)},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    time.sleep(8)  # inside the 15,000-case study
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err.decode()[-2000:]
    assert nb.read_bytes() == before
    assert not list(tmp_path.glob(".*.running.ipynb"))
    assert (scratch_root / "data" / "computed" / ".incomplete").exists()
