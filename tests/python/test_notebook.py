"""The example notebook runs top to bottom with Debian's `jupyter nbconvert --execute`
(jupyter-nbconvert) against a real xrld, as docs/python.md says to run it: scripts/python_client.sh
registers the venv as the Jupyter kernel "xrl", which the notebook names (Debian's default python3
kernel runs /usr/bin/python3, which has no xrl)."""
import json
import os
import pathlib
import subprocess
import sys

import nbformat

from xrl.v1 import jobs_pb2

REPO = pathlib.Path(__file__).resolve().parents[2]
NOTEBOOK = REPO / "client" / "python" / "examples" / "distill_cartpole.ipynb"


def _register_kernel(data_dir):
    """Runs scripts/python_client.sh on this test's venv, as docs/python.md says, with Jupyter's
    data dir in `data_dir`: it reinstalls xrl and registers the venv as the kernel "xrl" that
    the notebook names."""
    env = dict(os.environ, JUPYTER_DATA_DIR=str(data_dir))
    run = subprocess.run(["bash", str(REPO / "scripts" / "python_client.sh"), sys.prefix],
                         env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-4000:]
    kernel = json.loads((data_dir / "kernels" / "xrl" / "kernel.json").read_text())
    assert pathlib.Path(kernel["argv"][0]).parent == pathlib.Path(sys.prefix) / "bin", kernel


def _outputs(cell):
    text = []
    for out in cell.get("outputs", []):
        text.append(out.get("text", ""))
        text.append(out.get("data", {}).get("text/plain", ""))
    return "".join(text)


def test_example_notebook_executes_against_xrld(server, client, tmp_path):
    executed = tmp_path / "executed.ipynb"
    _register_kernel(tmp_path / "jupyter")
    # Debian's /usr/bin/jupyter with no kernel named: the notebook's own ("xrl").
    env = dict(os.environ, XRL_SERVER=server.target, JUPYTER_DATA_DIR=str(tmp_path / "jupyter"),
               JUPYTER_RUNTIME_DIR=str(tmp_path / "runtime"),
               JUPYTER_CONFIG_DIR=str(tmp_path / "config"), IPYTHONDIR=str(tmp_path / "ipython"))
    for name in ("XRL_TOKEN_FILE", "XRL_TLS_CA", "MPLBACKEND"):
        env.pop(name, None)
    run = subprocess.run(
        ["/usr/bin/jupyter", "nbconvert", "--to", "notebook", "--execute",
         "--ExecutePreprocessor.timeout=300",
         "--output", str(executed), str(NOTEBOOK)],
        env=env, cwd=tmp_path, capture_output=True, text=True, timeout=400)
    assert run.returncode == 0, run.stderr[-4000:]
    nb = nbformat.read(executed, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.get("execution_count") for c in code), "a cell did not run"
    assert not [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    everything = "\n".join(_outputs(c) for c in code)
    assert "Pole Angle" in everything  # the environment's names
    rules_cell = next(c for c in code if 'format="text"' in c.source)
    assert "|--- " in _outputs(rules_cell) and "class:" in _outputs(rules_cell)
    table_cell = next(c for c in code if "results_frame" in c.source)
    assert "PPO teacher" in _outputs(table_cell) and "DAgger tree d2" in _outputs(table_cell)
    plot_cell = code[-1]
    assert any("image/png" in o.get("data", {}) for o in plot_cell.get("outputs", [])), \
        "the bar plot was not drawn"
    # The notebook's jobs ran on this server: a DAgger depth-2 tree among them.
    assert any(j.spec.method == jobs_pb2.METHOD_DAGGER and j.spec.tree.max_depth == 2
               and j.state == "SUCCEEDED" for j in client.jobs(kind="distill", view="full"))
