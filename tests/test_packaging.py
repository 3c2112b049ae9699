"""The wheel: the apps and their configs inside p2a, no generic top-level name, and an app that
runs from the installed wheel outside the checkout (as after a plain `pip install`)."""

import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _wheel(tmp_path) -> Path:
    out = tmp_path / "dist"
    cmd = [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
           "-w", str(out), str(ROOT)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:   # no setuptools in this environment: let pip fetch the backend
        cmd.remove("--no-build-isolation")
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return next(out.glob("p2a-*.whl"))


def test_the_wheel_ships_the_apps_and_runs_one_outside_the_checkout(tmp_path):
    wheel = _wheel(tmp_path)
    names = zipfile.ZipFile(wheel).namelist()
    assert {n.split("/")[0] for n in names} == {"p2a", wheel.name.split("-py3")[0] + ".dist-info"}
    configs = [f"p2a/conf/{p.relative_to(ROOT / 'conf').as_posix()}"
               for p in (ROOT / "conf").rglob("*.yaml")]
    assert len(configs) > 10
    for path in ["p2a/apps/takeover.py", "p2a/_calibration/default_repeat.json", *configs]:
        assert path in names, path
    entry = zipfile.ZipFile(wheel).read(
        next(n for n in names if n.endswith("entry_points.txt"))).decode()
    assert "p2a-takeover = p2a.apps.takeover:main" in entry
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                    str(site), str(wheel)], check=True, capture_output=True, timeout=300)
    # -S: no site-packages processing, so the checkout's editable install cannot answer for
    # p2a; the dependencies come from this environment's site-packages, after the wheel's.
    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join([str(site), sysconfig.get_paths()["purelib"]]))
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    script = ("import sys, p2a; assert p2a.__file__.startswith(sys.argv[1]), p2a.__file__\n"
              "sys.argv = ['p2a-faults', 'mode=link', 'link.runs=2', 'hydra.run.dir=run']\n"
              "from p2a.apps.faults import main; main()")      # what the console script runs
    proc = subprocess.run([sys.executable, "-S", "-c", script, str(site)], cwd=outside, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "| adaptive |" in proc.stdout and (outside / "run" / "link.csv").exists()
    # the takeover's config is typed by schemas the app registers: it composes from the wheel
    script = ("import sys\n"
              "sys.argv = ['p2a-takeover', 'scenario=spatial', '--cfg', 'job']\n"
              "from p2a.apps.takeover import main; main()")
    proc = subprocess.run([sys.executable, "-S", "-c", script], cwd=outside, env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "shape: viviani" in proc.stdout and "tilt_deg: 20.0" in proc.stdout
