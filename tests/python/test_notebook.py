"""The example notebook runs top to bottom with Debian's `jupyter nbconvert --execute`
(jupyter-nbconvert) against a real xrld, in a kernel of this test's Python (the venv with xrl
installed)."""
import json
import os
import pathlib
import subprocess
import sys

import nbformat

from xrl.v1 import jobs_pb2

NOTEBOOK = (pathlib.Path(__file__).resolve().parents[2] / "client" / "python" / "examples"
            / "distill_cartpole.ipynb")


def _kernel_dir(root):
    """A Jupyter data dir whose "xrl-test" kernel is this interpreter (Debian's own python3
    kernelspec would run /usr/bin/python3, which has no xrl)."""
    kernel = root / "kernels" / "xrl-test"
    kernel.mkdir(parents=True)
    (kernel / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "xrl test", "language": "python"}))
    return root


def _outputs(cell):
    text = []
    for out in cell.get("outputs", []):
        text.append(out.get("text", ""))
        text.append(out.get("data", {}).get("text/plain", ""))
    return "".join(text)


def test_example_notebook_executes_against_xrld(server, client, tmp_path):
    executed = tmp_path / "executed.ipynb"
    env = dict(os.environ, XRL_SERVER=server.target,
               JUPYTER_PATH=str(_kernel_dir(tmp_path / "jupyter")),
               JUPYTER_RUNTIME_DIR=str(tmp_path / "runtime"),
               JUPYTER_CONFIG_DIR=str(tmp_path / "config"), IPYTHONDIR=str(tmp_path / "ipython"))
    for name in ("XRL_TOKEN_FILE", "XRL_TLS_CA", "MPLBACKEND"):
        env.pop(name, None)
    run = subprocess.run(
        ["/usr/bin/jupyter", "nbconvert", "--to", "notebook", "--execute",
         "--ExecutePreprocessor.kernel_name=xrl-test", "--ExecutePreprocessor.timeout=300",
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
